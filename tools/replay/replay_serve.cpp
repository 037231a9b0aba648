#include "tools/replay/replay_serve.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace sb::replay {
namespace {

void send_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::send(fd, data, size, MSG_NOSIGNAL);
    if (n <= 0) return;  // the browser went away; the next request gets the page again
    data += n;
    size -= static_cast<std::size_t>(n);
  }
}

}  // namespace

void serve_page(const std::string& html, int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0)
    throw std::runtime_error(std::string("replay --serve: socket: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0 ||
      ::listen(fd, 8) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    throw std::runtime_error("replay --serve: 127.0.0.1:" + std::to_string(port) + ": " + why);
  }
  std::fprintf(stderr, "replay: serving on http://127.0.0.1:%d/ (Ctrl-C to stop)\n", port);
  const std::string header =
      "HTTP/1.1 200 OK\r\nContent-Type: text/html; charset=utf-8\r\n"
      "Cache-Control: no-store\r\nConnection: close\r\nContent-Length: " +
      std::to_string(html.size()) + "\r\n\r\n";
  while (true) {
    const int client = ::accept(fd, nullptr, nullptr);
    if (client < 0) {
      if (errno == EINTR) continue;
      break;
    }
    char request[4096];
    const ssize_t got = ::recv(client, request, sizeof request, 0);  // the request line is enough
    if (got > 0) {
      send_all(client, header.data(), header.size());
      send_all(client, html.data(), html.size());
    }
    ::close(client);
  }
  ::close(fd);
}

}  // namespace sb::replay
