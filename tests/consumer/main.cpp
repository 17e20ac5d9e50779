// Links against an installed evalt and runs one stage: proves the exported package is usable.
#include <evalt/accumulation/edge_accumulator.hpp>

int main() {
  evalt::EdgeAccumulator accumulator({.resolution = {4, 3}});
  const evalt::Event events[] = {{.t = 0, .x = 1, .y = 2, .polarity = 1}};
  cv::Mat image;
  accumulator.accumulate(events, image);
  return image.at<unsigned char>(2, 1) == 100 ? 0 : 1;
}
