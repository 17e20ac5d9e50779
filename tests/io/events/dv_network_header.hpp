#pragma once
// What a DV network server sends first, for the tests that play one: the IOHeader with the
// XML description of its one stream.

#include <cstdint>
#include <string>

#include <flatbuffers/flatbuffers.h>

#include "aedat4_schema_generated.h"

namespace evalt::test {

/// The description of a server's one stream: the `dv` root, `outInfo`, the stream by its id
/// (0), its type identifier (`EVTS`), its info node with the sensor's size and `source`.
inline std::string dv_stream_xml(const std::string& type, int width, int height, const std::string& compression,
                                 const std::string& source) {
  return "<dv version=\"2.0\">\n    <node name=\"outInfo\" path=\"/outInfo/\">\n"
         "        <node name=\"0\" path=\"/outInfo/0/\">\n"
         "            <attr key=\"compression\" type=\"string\">" +
         compression +
         "</attr>\n"
         "            <attr key=\"originalModuleName\" type=\"string\">dv-processing</attr>\n"
         "            <attr key=\"originalOutputName\" type=\"string\">events</attr>\n"
         "            <attr key=\"typeIdentifier\" type=\"string\">" +
         type +
         "</attr>\n"
         "            <node name=\"info\" path=\"/outInfo/0/info/\">\n"
         "                <attr key=\"sizeX\" type=\"int\">" +
         std::to_string(width) + "</attr>\n                <attr key=\"sizeY\" type=\"int\">" + std::to_string(height) +
         "</attr>\n                <attr key=\"source\" type=\"string\">" + source +
         "</attr>\n            </node>\n        </node>\n    </node>\n</dv>\n";
}

/// The IOHeader as a network server sends it: size-prefixed, no data table (position -1).
inline std::string dv_network_header(aedat4::fb::Compression compression, const std::string& xml) {
  flatbuffers::FlatBufferBuilder b;
  b.ForceDefaults(true);
  const auto info = b.CreateString(xml);
  b.FinishSizePrefixed(aedat4::fb::CreateIoHeader(b, compression, -1, info), "IOHE");
  return {reinterpret_cast<const char*>(b.GetBufferPointer()), b.GetSize()};
}

}  // namespace evalt::test
