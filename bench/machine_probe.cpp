// What this machine's cores do for a multi-threaded code (docs/performance.md, "Threads"):
//  1. the one-way latency of a cache line moving between two cores (atomic ping-pong), which
//     every barrier and every shared line pays;
//  2. the time per sweep of a streaming kernel (9 arrays, the shape of the DEM drift) over n
//     elements on one thread, and over n/2 elements each on two threads of one process.
// A machine on which two threads scale shows a two-thread sweep time of about half the
// one-thread time; the project's 2-core VM does not.
//
//   machine_probe [n]   (default n = 1536, the travelling-wave box)
#include <omp.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

double pingpong_ns() {
    alignas(64) std::atomic<long> flag{0};
    const long rounds = 200000;
    double seconds = 0.0;
#pragma omp parallel num_threads(2)
    {
        const int tid = omp_get_thread_num();
        const auto t0 = std::chrono::steady_clock::now();
        for (long i = 0; i < rounds; ++i) {
            if (tid == 0) {
                flag.store(2 * i + 1, std::memory_order_release);
                while (flag.load(std::memory_order_acquire) != 2 * i + 2) {
                }
            } else {
                while (flag.load(std::memory_order_acquire) != 2 * i + 1) {
                }
                flag.store(2 * i + 2, std::memory_order_release);
            }
        }
        if (tid == 0)
            seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    return 0.5 * seconds / static_cast<double>(rounds) * 1e9;
}

// Seconds per sweep of each thread (max over threads) for nt threads over n elements.
double sweep_us(std::size_t n, int nt, int sweeps) {
    std::vector<std::vector<double>> a(9, std::vector<double>(n + 64, 1.0));
    double worst = 0.0;
#pragma omp parallel num_threads(nt) reduction(max : worst)
    {
        const auto t = static_cast<std::size_t>(omp_get_thread_num());
        const std::size_t b = n * t / static_cast<std::size_t>(nt),
                          e = n * (t + 1) / static_cast<std::size_t>(nt);
        double *x = a[0].data(), *y = a[1].data(), *z = a[2].data(), *vx = a[3].data(),
               *vy = a[4].data(), *vz = a[5].data(), *fx = a[6].data(), *fy = a[7].data(),
               *fz = a[8].data();
        const auto t0 = std::chrono::steady_clock::now();
        for (int s = 0; s < sweeps; ++s) {
            for (std::size_t p = b; p < e; ++p) {
                vx[p] += fx[p] * 1e-3;
                vy[p] += fy[p] * 1e-3;
                vz[p] += fz[p] * 1e-3;
                x[p] += vx[p] * 1e-6;
                y[p] += vy[p] * 1e-6;
                z[p] += vz[p] * 1e-6;
            }
            for (std::size_t p = b; p < e; ++p) {
                fx[p] = -x[p] * 1e-3;
                fy[p] = -y[p] * 1e-3;
                fz[p] = -z[p] * 1e-3;
            }
        }
        worst = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    return worst / sweeps * 1e6;
}

}  // namespace

int main(int argc, char** argv) {
    const std::size_t n = argc > 1 ? static_cast<std::size_t>(std::atol(argv[1])) : 1536;
    std::printf("core-to-core cache-line latency (one way): %.0f ns\n", pingpong_ns());
    const int sweeps = 20000;
    const double one = sweep_us(n, 1, sweeps), two = sweep_us(n, 2, sweeps);
    std::printf(
        "streaming sweep over %zu elements: 1 thread %.2f us, 2 threads %.2f us "
        "(each n/2): speed-up %.2f\n",
        n, one, two, one / two);
    return 0;
}
