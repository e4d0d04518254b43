#ifndef ROOMCAT_TESTS_SERVER_METRICS_SCRAPE_H_
#define ROOMCAT_TESTS_SERVER_METRICS_SCRAPE_H_

// The Prometheus endpoint scraped over real HTTP, as Prometheus would, for
// the tests that read a server's metrics.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <regex>
#include <string>

#include <gtest/gtest.h>

namespace roomcat::servertest {

// GET /metrics from 127.0.0.1:port; the whole response (headers + body).
inline std::string Scrape(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  EXPECT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    close(fd);
    ADD_FAILURE() << "cannot connect to the metrics port " << port;
    return "";
  }
  const std::string request = "GET /metrics HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n";
  EXPECT_EQ(write(fd, request.data(), request.size()), static_cast<ssize_t>(request.size()));
  std::string response;
  char buffer[4096];
  for (ssize_t n; (n = read(fd, buffer, sizeof(buffer))) > 0;) response.append(buffer, n);
  close(fd);
  return response;
}

// The value of `series` in a scrape, -1 when it is not there.
inline double Value(const std::string& text, const std::string& series) {
  // "series value" at the start of a line; the series is matched literally.
  const std::string escaped = std::regex_replace(series, std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)");
  std::smatch m;
  if (!std::regex_search(text, m, std::regex("(^|\\n)" + escaped + " ([0-9.e+-]+)"))) return -1;
  return std::stod(m[2]);
}

}  // namespace roomcat::servertest

#endif  // ROOMCAT_TESTS_SERVER_METRICS_SCRAPE_H_
