// Load-to-load latency of random reads over arrays of 1 to 128 MB: a pointer chase through one
// 64-byte line per element in a random cycle. Shows where this machine's caches end.
//   g++ -O2 -std=c++20 -o /tmp/memory_latency bench/memory_latency.cpp && /tmp/memory_latency
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <numeric>
#include <random>
#include <vector>

int main() {
  for (size_t mb : {1, 4, 16, 32, 64, 128}) {
    const size_t lines = mb * 1024 * 1024 / 64;
    std::vector<size_t> order(lines);
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), std::mt19937_64(1));
    std::vector<size_t> next(lines * 8);  // element k of line i at next[8 * i + k]; only k = 0 used
    for (size_t i = 0; i < lines; i++) next[order[i] * 8] = order[(i + 1) % lines] * 8;
    const int steps = 20000000;
    size_t p = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < steps; i++) p = next[p];
    const auto t1 = std::chrono::steady_clock::now();
    std::printf("%4zu MB: %6.1f ns per load%s\n", mb, std::chrono::duration<double, std::nano>(t1 - t0).count() / steps,
                p == SIZE_MAX ? "!" : "");
  }
}
