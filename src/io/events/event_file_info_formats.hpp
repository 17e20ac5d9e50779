#pragma once
// The descriptions of the formats with readers of their own, for `describe_event_file`.

#include <filesystem>

#include "evalt/io/events/event_file_info.hpp"

namespace evalt::io_detail {

EventFileInfo describe_jaer_aedat(const std::filesystem::path& path, const EventFileInfoOptions& options);
/// Prophesee RAW, or DAT when `dat`.
EventFileInfo describe_prophesee(const std::filesystem::path& path, bool dat, const EventFileInfoOptions& options);
/// ROS 1 bags, MCAP files and ROS 2 SQLite bags.
EventFileInfo describe_bag(const std::filesystem::path& path, const EventFileInfoOptions& options);

}  // namespace evalt::io_detail
