// stork-netdelay: a two-port Ethernet bridge that delays every frame by a fixed time, in user
// space. Test helper for the two-host test (tests/system/test_multihost.cc): it stands in for
// `tc qdisc ... netem delay`, which needs CONFIG_NET_SCH_NETEM (not built into this machine's
// kernel). Run it in a network namespace that holds one end of each of two veth pairs:
//
//   stork-netdelay --port-a r0 --port-b r1 --delay-us 200
//
// Frames arriving on one port leave the other port `delay` after their arrival (FIFO per
// direction, the relay's own transmissions are ignored). SIGINT/SIGTERM print the counts and exit 0.

#include <arpa/inet.h>
#include <linux/if_ether.h>
#include <linux/if_packet.h>
#include <net/if.h>
#include <poll.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <string>
#include <vector>

namespace {

volatile sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

std::int64_t NowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

struct Port {
  std::string name;
  int fd = -1;
  int ifindex = 0;
};

int OpenPort(Port& p) {
  p.ifindex = static_cast<int>(if_nametoindex(p.name.c_str()));
  if (p.ifindex == 0) {
    std::fprintf(stderr, "stork-netdelay: no interface '%s'\n", p.name.c_str());
    return -1;
  }
  p.fd = socket(AF_PACKET, SOCK_RAW | SOCK_NONBLOCK, htons(ETH_P_ALL));
  if (p.fd < 0) {
    std::fprintf(stderr, "stork-netdelay: AF_PACKET socket: %s (needs CAP_NET_RAW)\n", std::strerror(errno));
    return -1;
  }
  sockaddr_ll addr{};
  addr.sll_family = AF_PACKET;
  addr.sll_protocol = htons(ETH_P_ALL);
  addr.sll_ifindex = p.ifindex;
  if (bind(p.fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    std::fprintf(stderr, "stork-netdelay: bind %s: %s\n", p.name.c_str(), std::strerror(errno));
    return -1;
  }
  packet_mreq mr{};
  mr.mr_ifindex = p.ifindex;
  mr.mr_type = PACKET_MR_PROMISC;  // frames for the other side's MAC addresses too
  if (setsockopt(p.fd, SOL_PACKET, PACKET_ADD_MEMBERSHIP, &mr, sizeof(mr)) != 0) {
    std::fprintf(stderr, "stork-netdelay: promiscuous %s: %s\n", p.name.c_str(), std::strerror(errno));
    return -1;
  }
  return 0;
}

// veth hands frames to packet sockets before the sender's UDP checksum is filled in (checksum
// offload: the field holds only the pseudo-header sum). Re-sent as they are, the receiver drops
// them as corrupt. Recompute the checksum of unfragmented IPv4/UDP frames (fragmented datagrams
// are checksummed in software before fragmentation, so theirs are complete).
void FixUdpChecksum(unsigned char* f, std::size_t n) {
  if (n < 14 + 20 + 8 || f[12] != 0x08 || f[13] != 0x00) return;  // not IPv4
  unsigned char* ip = f + 14;
  const std::size_t ihl = static_cast<std::size_t>(ip[0] & 0x0f) * 4;
  if ((ip[0] >> 4) != 4 || ihl < 20 || ip[9] != 17) return;  // not UDP
  const unsigned frag = (static_cast<unsigned>(ip[6]) << 8 | ip[7]) & 0x3fff;  // MF + offset
  if (frag != 0) return;
  const std::size_t total = static_cast<std::size_t>(ip[2]) << 8 | ip[3];
  if (total < ihl + 8 || 14 + total > n) return;
  unsigned char* udp = ip + ihl;
  const std::size_t len = total - ihl;
  udp[6] = udp[7] = 0;
  std::uint32_t sum = 0;
  for (int k = 12; k < 20; k += 2) sum += static_cast<std::uint32_t>(ip[k]) << 8 | ip[k + 1];  // addresses
  sum += 17;
  sum += static_cast<std::uint32_t>(len);
  for (std::size_t k = 0; k + 1 < len; k += 2) sum += static_cast<std::uint32_t>(udp[k]) << 8 | udp[k + 1];
  if (len & 1) sum += static_cast<std::uint32_t>(udp[len - 1]) << 8;
  while (sum >> 16) sum = (sum & 0xffff) + (sum >> 16);
  std::uint16_t c = static_cast<std::uint16_t>(~sum & 0xffff);
  if (c == 0) c = 0xffff;  // 0 means "no checksum" in IPv4 UDP
  udp[6] = static_cast<unsigned char>(c >> 8);
  udp[7] = static_cast<unsigned char>(c & 0xff);
}

struct Frame {
  std::int64_t due_ns;
  std::vector<unsigned char> bytes;
};

struct Direction {
  Port* in;
  Port* out;
  std::deque<Frame> queue;
  std::uint64_t forwarded = 0, dropped = 0, bytes = 0;
};

void Usage(FILE* f) {
  std::fprintf(f,
               "stork-netdelay: bridge two interfaces, delaying every frame (user-space netem delay)\n"
               "usage: stork-netdelay --port-a IF --port-b IF [--delay-us US] [--max-queue N]\n"
               "  --delay-us   one-way delay per frame [us] (default 200)\n"
               "  --max-queue  frames held per direction before dropping (default 100000)\n");
}

}  // namespace

int main(int argc, char** argv) {
  Port a, b;
  double delay_us = 200.0;
  long max_queue = 100000;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "stork-netdelay: %s needs a value\n", arg.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (arg == "--help" || arg == "-h") {
      Usage(stdout);
      return 0;
    } else if (arg == "--port-a") {
      a.name = value();
    } else if (arg == "--port-b") {
      b.name = value();
    } else if (arg == "--delay-us") {
      char* end = nullptr;
      const char* v = value();
      delay_us = std::strtod(v, &end);
      if (end == v || *end != '\0' || !(delay_us >= 0.0 && delay_us <= 1e6)) {
        std::fprintf(stderr, "stork-netdelay: --delay-us must be a number in [0, 1e6], got '%s'\n", v);
        return 2;
      }
    } else if (arg == "--max-queue") {
      char* end = nullptr;
      const char* v = value();
      max_queue = std::strtol(v, &end, 10);
      if (end == v || *end != '\0' || max_queue < 1) {
        std::fprintf(stderr, "stork-netdelay: --max-queue must be a positive integer, got '%s'\n", v);
        return 2;
      }
    } else {
      std::fprintf(stderr, "stork-netdelay: unknown argument '%s'\n", arg.c_str());
      Usage(stderr);
      return 2;
    }
  }
  if (a.name.empty() || b.name.empty()) {
    std::fprintf(stderr, "stork-netdelay: --port-a and --port-b are required\n");
    return 2;
  }
  if (OpenPort(a) != 0 || OpenPort(b) != 0) return 1;
  signal(SIGINT, OnSignal);
  signal(SIGTERM, OnSignal);

  const auto delay_ns = static_cast<std::int64_t>(delay_us * 1e3);
  Direction dirs[2] = {{&a, &b, {}}, {&b, &a, {}}};
  std::vector<unsigned char> buf(65536);
  std::printf("stork-netdelay: %s <-> %s, %.0f us per frame\n", a.name.c_str(), b.name.c_str(), delay_us);
  std::fflush(stdout);

  while (!g_stop) {
    // Send what is due; find the next due time.
    std::int64_t now = NowNs();
    std::int64_t next_due = now + 100'000'000;  // wake at least every 100 ms for the signal flag
    for (Direction& d : dirs) {
      while (!d.queue.empty() && d.queue.front().due_ns <= now) {
        const Frame& f = d.queue.front();
        if (send(d.out->fd, f.bytes.data(), f.bytes.size(), 0) < 0) {
          ++d.dropped;  // e.g. ENOBUFS: a lost frame, as on a real link
        } else {
          ++d.forwarded;
          d.bytes += f.bytes.size();
        }
        d.queue.pop_front();
      }
      if (!d.queue.empty()) next_due = std::min(next_due, d.queue.front().due_ns);
    }
    pollfd fds[2] = {{a.fd, POLLIN, 0}, {b.fd, POLLIN, 0}};
    const std::int64_t wait_ns = std::max<std::int64_t>(0, next_due - NowNs());
    const timespec timeout{static_cast<time_t>(wait_ns / 1'000'000'000),
                           static_cast<long>(wait_ns % 1'000'000'000)};
    const int n = ppoll(fds, 2, &timeout, nullptr);
    if (n < 0) {
      if (errno == EINTR) continue;
      std::fprintf(stderr, "stork-netdelay: poll: %s\n", std::strerror(errno));
      return 1;
    }
    for (int k = 0; k < 2; ++k) {
      if (!(fds[k].revents & POLLIN)) continue;
      Direction& d = dirs[k];
      for (;;) {
        sockaddr_ll from{};
        socklen_t len = sizeof(from);
        const ssize_t got = recvfrom(d.in->fd, buf.data(), buf.size(), 0,
                                     reinterpret_cast<sockaddr*>(&from), &len);
        if (got < 0) break;  // EAGAIN: drained
        if (from.sll_pkttype == PACKET_OUTGOING) continue;  // our own transmission on this port
        if (static_cast<long>(d.queue.size()) >= max_queue) {
          ++d.dropped;
          continue;
        }
        FixUdpChecksum(buf.data(), static_cast<std::size_t>(got));
        d.queue.push_back(Frame{NowNs() + delay_ns, std::vector<unsigned char>(buf.begin(), buf.begin() + got)});
      }
    }
  }
  std::printf("stork-netdelay summary\n");
  std::printf("  %s -> %s  frames %llu, bytes %llu, dropped %llu\n", a.name.c_str(), b.name.c_str(),
              static_cast<unsigned long long>(dirs[0].forwarded),
              static_cast<unsigned long long>(dirs[0].bytes),
              static_cast<unsigned long long>(dirs[0].dropped));
  std::printf("  %s -> %s  frames %llu, bytes %llu, dropped %llu\n", b.name.c_str(), a.name.c_str(),
              static_cast<unsigned long long>(dirs[1].forwarded),
              static_cast<unsigned long long>(dirs[1].bytes),
              static_cast<unsigned long long>(dirs[1].dropped));
  return 0;
}
