#pragma once
/// Inlining attributes of the hot kernels (GCC and Clang; no-ops elsewhere).

/// Forces inlining of a per-pair or per-bond kernel into its loop (GCC,
/// Clang): without it the kernel is a call per item, its arguments spilled
/// to memory.
#ifndef PDEM_ALWAYS_INLINE
#if defined(__GNUC__) || defined(__clang__)
#define PDEM_ALWAYS_INLINE [[gnu::always_inline]] inline
#else
#define PDEM_ALWAYS_INLINE inline
#endif
#endif

/// Keeps a function out of line and uncloned (GCC's IPA would otherwise
/// specialise copies per call site): one compiled body for every caller.
#ifndef PDEM_NOINLINE
#if defined(__clang__)
#define PDEM_NOINLINE [[gnu::noinline]]
#elif defined(__GNUC__)
#define PDEM_NOINLINE [[gnu::noipa]]
#else
#define PDEM_NOINLINE
#endif
#endif

/// Inlines a lambda into each of its call sites (a lane body used by two
/// vector loops, which the inliner would otherwise leave out of line).
#ifndef PDEM_INLINE_LAMBDA
#if defined(__GNUC__)
#define PDEM_INLINE_LAMBDA __attribute__((always_inline))
#else
#define PDEM_INLINE_LAMBDA
#endif
#endif
