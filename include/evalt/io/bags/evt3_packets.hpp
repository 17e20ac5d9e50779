#pragma once
/// @file
/// EVT3 payloads of `event_camera_msgs/EventPacket`, as Prophesee's ROS drivers record them.

#include <memory>
#include <string>

#include "evalt/io/bags/ros_messages.hpp"

namespace evalt {

/// A decoder of a topic's EVT3 packets, one stream across them (EVT3 keeps its time and address
/// state from word to word, and a packet may end anywhere). The sensor's size is the first
/// packet's. EVT3 carries the camera's own clock, and the packet's `time_base` is undefined for
/// it: every event is shifted onto the bag's clock by one offset, the header stamp of the first
/// packet that holds an event less that event's time, so that events keep the camera's exact
/// spacing. An
/// error's byte offset counts in the topic's EVT3 stream, as `source` says.
std::shared_ptr<PacketEventDecoder> make_evt3_packet_decoder(std::string source);

}  // namespace evalt
