// Plays a camera on the network for the live tests: serves an event file as DV's network
// output does (the IOHeader on connecting, then packets of at most --packet-us of events, each
// sent when its last event is due), to one client, while it runs a command:
//   dv_stream_server EVENTS [--packet-us N] -- COMMAND ARGS...
// `{events}` in the command's arguments becomes tcp:127.0.0.1:PORT. It exits with the
// command's status (1 if the stream could not be served).
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <flatbuffers/flatbuffers.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include "aedat4_schema_generated.h"
#include "dv_network_header.hpp"
#include "evalt/core/event_source.hpp"
#include "evalt/io/events/event_file.hpp"

namespace {

namespace fb = evalt::aedat4::fb;

std::string header(int width, int height) {
  return evalt::test::dv_network_header(fb::Compression::None,
                                        evalt::test::dv_stream_xml("EVTS", width, height, "NONE", "dv_stream_server"));
}

std::string packet(evalt::EventView events) {
  flatbuffers::FlatBufferBuilder b;
  std::vector<fb::Event> v;
  v.reserve(events.size());
  for (const evalt::Event& e : events) {
    v.emplace_back(e.t, static_cast<std::int16_t>(e.x), static_cast<std::int16_t>(e.y), e.polarity != 0);
  }
  b.FinishSizePrefixed(fb::CreateEventPacket(b, b.CreateVectorOfStructs(v)), "EVTS");
  std::string out(8, '\0');
  const std::int32_t id = 0, size = static_cast<std::int32_t>(b.GetSize());
  std::memcpy(out.data(), &id, 4);
  std::memcpy(out.data() + 4, &size, 4);
  out.append(reinterpret_cast<const char*>(b.GetBufferPointer()), b.GetSize());
  return out;
}

bool send_all(int fd, const std::string& bytes) {
  for (std::size_t at = 0; at < bytes.size();) {
    const ssize_t n = ::send(fd, bytes.data() + at, bytes.size() - at, MSG_NOSIGNAL);
    if (n <= 0) return false;
    at += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::int64_t packet_us = 1000;
  int arg = 2;
  if (argc > 3 && std::string(argv[2]) == "--packet-us") {
    packet_us = std::stoll(argv[3]);
    arg = 4;
  }
  if (argc < arg + 2 || std::string(argv[arg]) != "--" || packet_us < 1) {
    std::fprintf(stderr, "usage: %s EVENTS [--packet-us N] -- COMMAND ARGS...\n", argv[0]);
    return 2;
  }
  evalt::EventBuffer events;
  int width = 0, height = 0;
  try {
    evalt::EventFileReader reader(argv[1]);
    events = evalt::read_all(reader);
    width = reader.resolution().width;
    height = reader.resolution().height;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  const int listener = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof a;
  if (::bind(listener, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(listener, 1) != 0 ||
      ::getsockname(listener, reinterpret_cast<sockaddr*>(&a), &length) != 0) {
    std::perror("dv_stream_server: listen");
    return 1;
  }
  const std::string address = "tcp:127.0.0.1:" + std::to_string(ntohs(a.sin_port));
  std::vector<std::string> args;
  for (int i = arg + 1; i < argc; ++i) {
    std::string s = argv[i];
    for (std::size_t p; (p = s.find("{events}")) != std::string::npos;) s.replace(p, 8, address);
    args.push_back(s);
  }
  const pid_t child = ::fork();
  if (child == 0) {
    ::close(listener);
    std::vector<char*> v;
    for (std::string& s : args) v.push_back(s.data());
    v.push_back(nullptr);
    ::execvp(v[0], v.data());
    std::perror("dv_stream_server: exec");
    _exit(127);
  }
  // Serve one client while the command runs; it connects when it is ready for events.
  int status = 0;
  bool served = false;
  for (;;) {
    if (::waitpid(child, &status, WNOHANG) == child) break;
    pollfd p{listener, POLLIN, 0};
    if (served || ::poll(&p, 1, 100) <= 0) {
      if (served) ::waitpid(child, &status, 0);
      if (served) break;
      continue;
    }
    const int c = ::accept(listener, nullptr, nullptr);
    if (c < 0) continue;
    served = true;
    const auto start = std::chrono::steady_clock::now();
    bool ok = send_all(c, header(width, height));
    std::size_t packets = 0;
    for (std::size_t i = 0; ok && i < events.size();) {
      std::size_t j = i + 1;
      while (j < events.size() && events[j].t - events[i].t < packet_us) ++j;
      std::this_thread::sleep_until(start + std::chrono::microseconds(events[j - 1].t - events.front().t));
      ok = send_all(c, packet(evalt::EventView(events).subspan(i, j - i)));
      ++packets;
      i = j;
    }
    ::close(c);
    std::fprintf(stderr, "dv_stream_server: %zu events in %zu packets to %s%s\n", events.size(), packets,
                 address.c_str(), ok ? "" : " (the client left early)");
  }
  ::close(listener);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}
