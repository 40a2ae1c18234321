// Which BLAS LibTorch runs on, and what it costs: one forward+backward of two 256-256 tanh MLPs
// on 1280 rows (an ACERAC-sized update). Run it as is and with
// LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/blas to compare with the reference BLAS.
#include <malloc.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "acerac/core/agent/mlp.h"

int main() {
    mallopt(M_MMAP_THRESHOLD, 256 << 20);
    mallopt(M_TRIM_THRESHOLD, 512 << 20);
    torch::set_num_threads(1);
    torch::manual_seed(0);
    acerac::MlpOptions o;
    o.in = 28;
    o.out = 8;
    acerac::Mlp actor(o);
    o.out = 1;
    acerac::Mlp critic(o);
    auto x = torch::randn({1280, 28});
    std::vector<double> ms;
    for (int rep = 0; rep < 30; ++rep) {
        auto t0 = std::chrono::steady_clock::now();
        auto loss = actor->forward(x).pow(2).mean() + critic->forward(x).pow(2).mean();
        actor->zero_grad();
        critic->zero_grad();
        loss.backward();
        ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count());
    }
    std::sort(ms.begin(), ms.end());
    std::set<std::string> blas;
    std::ifstream maps("/proc/self/maps");
    std::string line;
    while (std::getline(maps, line)) {
        auto pos = line.find('/');
        if (pos == std::string::npos) continue;
        std::string path = line.substr(pos);
        if (path.find("blas") != std::string::npos && path.find(".so") != std::string::npos) {
            blas.insert(path);
        }
    }
    for (const auto& p : blas) std::printf("loaded: %s\n", p.c_str());
    std::printf("fwd+bwd of two 256-256 MLPs on 1280 rows: median %.2f ms (min %.2f)\n",
                ms[ms.size() / 2], ms.front());
    return 0;
}
