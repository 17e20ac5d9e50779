#pragma once
// `evalt bench`: the throughput harness (see evalt/pipeline/throughput.hpp).

#include <string>
#include <vector>

namespace evalt::app {

struct BenchOptions {
  std::string json, flight;
  std::vector<double> rates{5, 20, 50, 100, 200, 400};  // MEPS
  std::vector<double> windows_ms{10, 20};
  std::vector<int> threads;  // empty: 1 and all
  int slices = 15;
  double max_rate = 800;  // upper end of the bisection, MEPS
};

void bench(const BenchOptions& options);

}  // namespace evalt::app
