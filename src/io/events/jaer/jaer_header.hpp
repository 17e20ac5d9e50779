#pragma once
// The `#` header of an AEDAT 2.0 or 3.1 file: what the decoders need from it.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core/types.hpp>

#include "block_reader.hpp"
#include "evalt/io/events/jaer_aedat.hpp"

namespace evalt::jaer {

struct JaerSource {
  int id = 0;
  std::string device;
  std::int64_t line_offset = 0;
};

struct JaerHeader {
  JaerAedatVersion version = JaerAedatVersion::v2_0;
  std::string chip_class;              // 2.0: the `# AEChip:` class, empty when none
  std::int64_t chip_line_offset = -1;  // of that line
  std::vector<JaerSource> sources;     // 3.1: the `#Source N:` lines, in order
  cv::Size declared_size{0, 0};        // 3.1: dvsSizeX, dvsSizeY of a configuration dump
  std::int64_t end_offset = 0;         // the first byte after the header
};

/// Reads the header from the reader's position (the file's start), leaving it after the
/// header. Throws `InputError` naming `name`.
JaerHeader read_header(BlockReader& in, const std::string& name);

/// The DAVIS chip a jAER AEChip class name stands for (`eu.seebetter.ini.chips.davis.Davis346B`),
/// or `from_file` when none of those read.
JaerChip chip_of_class(const std::string& chip_class);
/// The sensor size of a libcaer source description (`DAVIS346B`), or {0, 0} when unknown.
cv::Size size_of_device(const std::string& device);
cv::Size size_of_chip(JaerChip chip);
/// Header text echoed in a message: printable ASCII, the rest as \xNN, at most 200 characters.
std::string shown(std::string_view s);

}  // namespace evalt::jaer
