// The bound on every thread count segstereo takes (options fields and
// function arguments named `threads`).
#pragma once

namespace segstereo {

// Far above any useful count (the work is split into at most a few thousand
// pieces), and low enough that derived counts (8 bands per thread) stay
// small ints. A larger request is an InvalidArgument naming the field, not
// an attempt to start that many threads. Starting fewer than requested can
// still fail (the process's thread or memory limits): that is a
// std::system_error saying which thread could not start, after the threads
// already started have been joined.
inline constexpr int kMaxThreads = 1024;

}  // namespace segstereo
