// Links against an installed evalt and runs the README's example on the bundled fixture:
// proves the exported package is usable and the README's code compiles and works.
#include <evalt/accumulation/edge_accumulator.hpp>
#include <evalt/io/csv_event_reader.hpp>
#include <evalt/slicing/slicer.hpp>

#include <opencv2/core.hpp>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  // --- as in README.md ---
  evalt::CsvEventReader reader(argv[1], {.resolution = {640, 480}});
  evalt::Slicer slicer({.window_us = 20'000});              // 20 ms time windows
  evalt::EdgeAccumulator accumulator({.resolution = {640, 480}, .contribution = 100});
  cv::Mat edges;                                            // reused for every slice
  evalt::EventBuffer batch;                                 // reused for every batch
  auto on_slice = [&](const evalt::Slice& slice) {          // slice.events: a view, valid here only
    accumulator.accumulate(slice.events, edges);
    // ... features, flow, altitude at slice.mid_time()
  };
  while (reader.read(batch)) slicer.push(batch, on_slice);
  slicer.flush(on_slice);
  // --- end of the README's example ---
  // The fixture spans 0.1 s: five 20 ms slices, the last one's edge image not empty.
  return cv::countNonZero(edges) > 0 ? 0 : 1;
}
