// The global operator new replaced by one that counts (g_news), for the tests of "allocates
// nothing" contracts. It defines the replacements, so exactly one source file of a test
// executable includes it.
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

inline std::atomic<long> g_news{0};

void* operator new(std::size_t n) {
  ++g_news;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
// The replacements pair malloc with free by design; GCC cannot see that through inlining.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop
