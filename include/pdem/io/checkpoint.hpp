#pragma once
/// Checkpoint and restart: the full state of a solver in one binary file,
/// written atomically, verified on reading.

#include <pdem/errors.hpp>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <unistd.h>  // fsync

namespace pdem::io {

namespace detail {

/// FNV-1a 64-bit hash: detects a corrupt file or a checkpoint of another scene.
struct Fnv1a {
  std::uint64_t h = 1469598103934665603ull;
  void add(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < n; ++k) {
      h ^= p[k];
      h *= 1099511628211ull;
    }
  }
};

/// Binary writer that hashes everything it writes.
class Out {
public:
  explicit Out(std::vector<char>& buf) : m_buf(buf) {}
  template <class V>
    requires std::is_trivially_copyable_v<V>
  void pod(const V& v) {
    raw(&v, sizeof v);
  }
  template <class V>
    requires std::is_trivially_copyable_v<V>
  void vec(const std::vector<V>& v) {
    pod(std::uint64_t(v.size()));
    raw(v.data(), v.size() * sizeof(V));
  }
  void raw(const void* p, std::size_t n) {
    const char* c = static_cast<const char*>(p);
    m_buf.insert(m_buf.end(), c, c + n);
  }

private:
  std::vector<char>& m_buf;
};

/// Binary reader with bounds checks: a truncated file is an error, never UB.
class In {
public:
  In(const std::vector<char>& buf, std::string path) : m_buf(buf), m_path(std::move(path)) {}
  template <class V>
    requires std::is_trivially_copyable_v<V>
  V pod() {
    V v;
    raw(&v, sizeof v);
    return v;
  }
  template <class V>
    requires std::is_trivially_copyable_v<V>
  void vec(std::vector<V>& v, std::size_t expected, const char* what) {
    const auto n = pod<std::uint64_t>();
    if (n != expected)
      throw IoError(m_path, "pdem: checkpoint '" + m_path + "' does not match this run: " + what + " has " +
                               std::to_string(n) + " entries, the solver has " + std::to_string(expected));
    v.resize(n);
    raw(v.data(), n * sizeof(V));
  }
  void raw(void* p, std::size_t n) {
    if (m_pos + n > m_buf.size()) throw IoError(m_path, "pdem: checkpoint '" + m_path + "' is truncated");
    if (n == 0) return;  // p may be an empty vector's null data(): memcpy must not see it
    std::memcpy(p, m_buf.data() + m_pos, n);
    m_pos += n;
  }
  std::size_t pos() const noexcept { return m_pos; }

private:
  const std::vector<char>& m_buf;
  std::string m_path;
  std::size_t m_pos = 0;
};

/// Format 3: magic, scalar size, scene fingerprint, model fingerprint, ...
/// state ..., user bytes, their length (u64), checksum (u64). The length
/// follows the user bytes, so read_checkpoint_user() finds them from the
/// end of the file without a solver. Format 2 had no model fingerprint (it
/// is still read, without that check); format 1 (before 0.1.x) held the
/// length before the user bytes.
inline constexpr char checkpoint_magic[8] = {'P', 'D', 'E', 'M', 'C', 'K', 'P', '3'};
inline constexpr char checkpoint_magic_v2[8] = {'P', 'D', 'E', 'M', 'C', 'K', 'P', '2'};
inline constexpr char checkpoint_magic_v1[8] = {'P', 'D', 'E', 'M', 'C', 'K', 'P', '1'};

/// The whole file `path`, its magic and checksum verified: the one place a
/// checkpoint's integrity is checked. Throws pdem::IoError naming the
/// file and the reason (missing, not a checkpoint, older format, corrupt).
inline std::vector<char> read_verified(const std::filesystem::path& path) {
  const std::string p = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(p, "pdem: cannot open checkpoint '" + p + "'");
  std::vector<char> buf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t m = sizeof checkpoint_magic;
  if (buf.size() >= m && std::memcmp(buf.data(), checkpoint_magic_v1, m) == 0)
    throw IoError(p, "pdem: checkpoint '" + p + "' is in format 1 (an older pdem); this pdem reads formats 2 and 3");
  if (buf.size() < m + 16 ||
      (std::memcmp(buf.data(), checkpoint_magic, m) != 0 && std::memcmp(buf.data(), checkpoint_magic_v2, m) != 0))
    throw IoError(p, "pdem: '" + p + "' is not a pdem checkpoint (bad magic)");
  Fnv1a sum;
  sum.add(buf.data(), buf.size() - 8);
  std::uint64_t stored;
  std::memcpy(&stored, buf.data() + buf.size() - 8, 8);
  if (stored != sum.h) throw IoError(p, "pdem: checkpoint '" + p + "' is corrupt (checksum mismatch)");
  return buf;
}

/// Length of the user bytes of a verified checkpoint buffer.
inline std::uint64_t user_size(const std::vector<char>& buf, const std::string& path) {
  std::uint64_t n;
  std::memcpy(&n, buf.data() + buf.size() - 16, 8);
  if (n > buf.size() - 16 - sizeof checkpoint_magic)
    throw IoError(path, "pdem: checkpoint '" + path + "' is malformed (user bytes longer than the file)");
  return n;
}

/// Hash of what defines the discretisation: node count, reference
/// positions, families. A checkpoint of another scene is rejected.
template <class S>
std::uint64_t scene_fingerprint(const S& s) {
  Fnv1a f;
  const auto& st = s.state();
  const std::uint64_t n = st.size();
  f.add(&n, sizeof n);
  f.add(st.X.x.data(), n * sizeof(st.X.x[0]));
  f.add(st.X.y.data(), n * sizeof(st.X.y[0]));
  f.add(st.X.z.data(), n * sizeof(st.X.z[0]));
  f.add(st.gid.data(), n * sizeof(st.gid[0]));
  const auto& fam = s.families();
  f.add(fam.offsets.data(), fam.offsets.size() * sizeof(fam.offsets[0]));
  f.add(fam.neighbors.data(), fam.neighbors.size() * sizeof(fam.neighbors[0]));
  return f.h;
}

/// Hash of the physics the state evolves under: node masses, contact radii,
/// each body's material, and the parameters of the bond laws and of the
/// contact law where they list them (an optional `parameters()` returning
/// doubles, concepts.hpp). A run resumed under other physics would go on,
/// silently, as another run; the check refuses it.
template <class S>
std::uint64_t model_fingerprint(const S& s) {
  Fnv1a f;
  const auto& st = s.state();
  f.add(st.mass.data(), st.mass.size() * sizeof(st.mass[0]));
  f.add(s.radius().data(), s.radius().size() * sizeof(double));
  for (const auto& b : s.bodies()) {
    const auto& m = b.material;
    const double v[] = {m.E, m.rho, m.nu, m.restitution, m.friction, double(m.group)};
    f.add(v, sizeof v);
  }
  auto add_parameters = [&f](const auto& law) {
    if constexpr (requires { law.parameters(); })
      for (const double p : law.parameters()) f.add(&p, sizeof p);
  };
  for (const auto& law : s.laws()) add_parameters(law);
  if constexpr (requires { S::contact_type::enabled; }) {
    if constexpr (S::contact_type::enabled) add_parameters(s.contact_law());
  }
  return f.h;
}

}  // namespace detail

/// Writes the full state of solver `s` to `path` atomically (a temporary
/// file, fsync, rename): positions, displacements, velocities, prescribed
/// dofs, bond history, the clock and, when the solver has them, contact
/// and wall state (through `s.save_extra(Out&)`), plus `user` bytes (e.g.
/// the driver's output counters). A crash while writing leaves the previous
/// checkpoint intact. Throws pdem::IoError naming the path on failure.
template <class S>
void save_checkpoint(const S& s, const std::filesystem::path& path, const std::string& user = {}) {
  std::vector<char> buf;
  detail::Out out(buf);
  out.raw(detail::checkpoint_magic, sizeof detail::checkpoint_magic);
  out.pod(std::uint32_t(sizeof(typename S::scalar_type)));
  out.pod(detail::scene_fingerprint(s));
  out.pod(detail::model_fingerprint(s));
  out.pod(std::int64_t(s.step_count()));
  out.pod(s.time());
  out.pod(s.dt());
  const auto& st = s.state();
  for (const auto* f : {&st.u, &st.v, &st.f, &st.v_fix}) {
    out.vec(f->x);
    out.vec(f->y);
    out.vec(f->z);
  }
  out.vec(st.fix);
  out.vec(s.bond_history());
  if constexpr (requires(detail::Out& o) { s.save_extra(o); }) s.save_extra(out);
  out.raw(user.data(), user.size());
  out.pod(std::uint64_t(user.size()));
  detail::Fnv1a sum;
  sum.add(buf.data(), buf.size());
  out.pod(sum.h);

  const auto tmp = std::filesystem::path(path.string() + ".tmp");
  std::FILE* f = std::fopen(tmp.string().c_str(), "wb");
  if (!f) throw IoError(tmp, "pdem: cannot write checkpoint '" + tmp.string() + "'");
  const bool ok = std::fwrite(buf.data(), 1, buf.size(), f) == buf.size() && std::fflush(f) == 0 && ::fsync(fileno(f)) == 0;
  std::fclose(f);
  if (!ok) throw IoError(tmp, "pdem: writing checkpoint '" + tmp.string() + "' failed (disk full?)");
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw IoError(path, "pdem: cannot rename checkpoint to '" + path.string() + "': " + ec.message());
}

/// Restores the state saved by save_checkpoint into `s`, which must have
/// been built from the same scene and options. A corrupt, truncated or
/// mismatched checkpoint (other scene, other precision) is rejected with
/// pdem::IoError saying why. @return the `user` bytes saved with it.
template <class S>
std::string load_checkpoint(S& s, const std::filesystem::path& path) {
  const std::vector<char> buf = detail::read_verified(path);
  const std::string p = path.string();
  detail::In r(buf, p);
  char magic[8];
  r.raw(magic, 8);
  const auto scalar = r.pod<std::uint32_t>();
  if (scalar != sizeof(typename S::scalar_type))
    throw IoError(p, "pdem: checkpoint '" + p + "' was written in " + (scalar == 4 ? "float" : "double") +
                             " precision; this solver uses " + (sizeof(typename S::scalar_type) == 4 ? "float" : "double"));
  if (r.pod<std::uint64_t>() != detail::scene_fingerprint(s))
    throw IoError(p, "pdem: checkpoint '" + p +
                             "' belongs to another scene (node positions or families differ: other resolution, "
                             "geometry or horizon?)");
  if (std::memcmp(magic, detail::checkpoint_magic, 8) == 0 && r.pod<std::uint64_t>() != detail::model_fingerprint(s))
    throw IoError(p, "pdem: checkpoint '" + p +
                             "' was written under other physics: the node masses, contact radii, body materials or "
                             "law parameters differ from this solver's (other density, material or law?)");
  const auto step = r.pod<std::int64_t>();
  const auto time = r.pod<double>();
  const auto dt = r.pod<double>();
  auto& st = s.state();
  const std::size_t n = st.size();
  for (auto* f : {&st.u, &st.v, &st.f, &st.v_fix}) {
    r.vec(f->x, n, "a node field");
    r.vec(f->y, n, "a node field");
    r.vec(f->z, n, "a node field");
  }
  r.vec(st.fix, n, "the prescribed dofs");
  r.vec(s.bond_history(), s.num_bonds(), "the bond history");
  if constexpr (requires(detail::In& i) { s.load_extra(i); }) s.load_extra(r);
  const auto nu = detail::user_size(buf, p);
  std::string user(nu, '\0');
  r.raw(user.data(), nu);
  r.pod<std::uint64_t>();
  if (r.pos() + 8 != buf.size()) throw IoError(p, "pdem: checkpoint '" + p + "' has trailing data");
  s.set_clock(step, time);
  s.set_time_step(dt);
  // The saved forces are those of the saved state: restarting with them
  // keeps the run bitwise identical to an uninterrupted one.
  s.mark_forces_current();
  return user;
}

/// The `user` bytes saved with the checkpoint `path` (save_checkpoint's
/// last argument), read without a solver after the same verification as
/// load_checkpoint (magic, format, checksum): a driver can read its own
/// record, e.g. the options a run was started with, before it builds the
/// solver, and a corrupt file is refused before any output is touched.
/// Throws pdem::IoError naming the file and the reason.
inline std::string read_checkpoint_user(const std::filesystem::path& path) {
  const std::vector<char> buf = detail::read_verified(path);
  const auto n = detail::user_size(buf, path.string());
  return std::string(buf.data() + buf.size() - 16 - n, n);
}

}  // namespace pdem::io
