#pragma once
/// @file
/// Where a stream of sensor samples (IMU, telemetry, ground truth) comes from: a CSV file read
/// a row at a time, or a log in memory. A run over a long flight pulls its sensors as the
/// events advance, so that its memory does not grow with the flight.

#include <cstddef>
#include <span>
#include <utility>
#include <vector>

#include "evalt/core/samples.hpp"

namespace evalt {

/// A time-ordered stream of samples, pulled one at a time.
template <class Sample>
class SampleSource {
public:
  virtual ~SampleSource() = default;
  /// The next sample, or nullptr at the end; valid until the next call. Throws `InputError`
  /// on bad input (`ConfigError` when a clock offset takes a time out of range).
  virtual const Sample* next() = 0;
};

/// Hands out the samples of a log the caller keeps alive.
template <class Sample>
class SampleViewSource final : public SampleSource<Sample> {
public:
  explicit SampleViewSource(std::span<const Sample> samples) noexcept : samples_(samples) {}
  const Sample* next() override { return next_ < samples_.size() ? &samples_[next_++] : nullptr; }

private:
  std::span<const Sample> samples_;
  std::size_t next_ = 0;
};

/// Hands out the samples of a log it owns.
template <class Sample>
class SampleVectorSource final : public SampleSource<Sample> {
public:
  explicit SampleVectorSource(std::vector<Sample> samples) noexcept : samples_(std::move(samples)) {}
  const Sample* next() override { return next_ < samples_.size() ? &samples_[next_++] : nullptr; }

private:
  std::vector<Sample> samples_;
  std::size_t next_ = 0;
};

/// The sensor streams of one flight, each in time order on the events' clock.
struct FlightSensors {
  SampleSource<ImuSample>& imu;
  SampleSource<TelemetrySample>& telemetry;
  SampleSource<GroundTruthSample>* truth = nullptr;  ///< nullptr: no ground truth
};

/// Every remaining sample of `source` (short logs: tests, benchmarks).
template <class Sample>
std::vector<Sample> read_all(SampleSource<Sample>& source) {
  std::vector<Sample> all;
  while (const Sample* s = source.next()) all.push_back(*s);
  return all;
}

}  // namespace evalt
