#pragma once
/// The null contact policy.

#include <pdem/concepts.hpp>

namespace pdem {

/// No contact at all: the solver compiles the contact stage out, so a
/// PD-only scene does no contact work and stores no contact state.
struct NoContact {
  static constexpr bool enabled = false;
};

static_assert(ContactLaw<NoContact>);

}  // namespace pdem
