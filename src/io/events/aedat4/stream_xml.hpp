#pragma once
// The stream description in an AEDAT4 IOHeader: a small XML tree of <node name=...> elements with
// <attr key=... type=...>value</attr> children. Streams are the numerically named children of
// a node named "outInfo", wherever that sits in the tree (DV recordings put it under
// /mainloop/Recorder/; other writers differ).

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "evalt/io/events/aedat4.hpp"

namespace evalt::aedat4 {

/// Parses the streams; returns nothing for text that is not well-formed enough to read.
std::optional<std::vector<Aedat4Stream>> parse_stream_xml(std::string_view xml);

/// The XML evalt writes: DV's layout, so that DV tools find the streams where they expect them.
std::string make_stream_xml(const std::vector<Aedat4Stream>& streams, Aedat4Compression compression);

}  // namespace evalt::aedat4
