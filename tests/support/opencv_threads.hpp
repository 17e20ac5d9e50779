#pragma once
// OpenCV's thread pool at a given size for a scope: what the simulator's thread tests and
// benchmarks run under.

#include <opencv2/core/utility.hpp>

namespace evalt::test {

/// OpenCV's pool at `n` threads while in scope (1: the pool off), then as it was.
class OpenCvThreads {
public:
  explicit OpenCvThreads(int n) : saved_(cv::getNumThreads()) { cv::setNumThreads(n); }
  ~OpenCvThreads() { cv::setNumThreads(saved_); }
  OpenCvThreads(const OpenCvThreads&) = delete;
  OpenCvThreads& operator=(const OpenCvThreads&) = delete;

private:
  int saved_;
};

}  // namespace evalt::test
