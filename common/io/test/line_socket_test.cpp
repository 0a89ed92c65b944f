// TCP lines over loopback: lines both ways whatever the segments, an
// overlong line cut off and reported, a closed peer seen.
#include "auvmap/common/line_socket.hpp"

#include "auvmap/common/demand.hpp"

#include <gtest/gtest.h>

#include <sys/socket.h>

#include <chrono>
#include <thread>

namespace auvmap {
namespace {

std::vector<std::string> ReadFor(LineConnection& c, std::size_t n, std::string* why = nullptr) {
  std::vector<std::string> got;
  for (int i = 0; i < 200 && got.size() < n && c.open(); ++i) {
    WaitReadable({c.fd()}, 0.02);
    for (auto& l : c.ReadLines(why)) got.push_back(std::move(l));
  }
  return got;
}

TEST(LineSocket, LinesCrossBothWaysAndACloseIsSeen) {
  LineListener listener("127.0.0.1", 0, "--listen");
  ASSERT_GT(listener.port(), 0);
  std::string why;
  auto client = LineConnection::Connect("127.0.0.1", listener.port(), 2.0, &why);
  ASSERT_TRUE(client) << why;
  std::optional<LineConnection> server;
  for (int i = 0; i < 100 && !server; ++i) {
    WaitReadable({listener.fd()}, 0.02);
    server = listener.Accept();
  }
  ASSERT_TRUE(server);
  ASSERT_TRUE(client->Write("$BPSTS,000001.000,1,ok*00"));
  ASSERT_TRUE(client->Write("second"));
  EXPECT_EQ(ReadFor(*server, 2), (std::vector<std::string>{"$BPSTS,000001.000,1,ok*00", "second"}));
  // A line split over two segments, and an overlong one cut off.
  ::send(server->fd(), "par", 3, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ::send(server->fd(), "tial\r\n", 6, 0);
  const std::string huge(2000, 'x');
  ASSERT_TRUE(server->Write(huge));
  ASSERT_TRUE(server->Write("after"));
  EXPECT_EQ(ReadFor(*client, 2), (std::vector<std::string>{"partial", "after"}));
  const auto overlong = client->TakeOverlong();
  ASSERT_EQ(overlong.size(), 1u);
  EXPECT_EQ(overlong[0], std::string(80, 'x'));
  server->Close();
  ReadFor(*client, 1, &why);
  EXPECT_FALSE(client->open());
  EXPECT_NE(why.find("closed by 127.0.0.1:"), std::string::npos) << why;
  EXPECT_FALSE(client->Write("gone"));
}

TEST(LineSocket, ConnectingWhereNothingListensSaysWhy) {
  int port = 0;
  {
    LineListener probe("127.0.0.1", 0, "--listen");
    port = probe.port();
  }  // closed again: nothing listens there now
  std::string why;
  EXPECT_FALSE(LineConnection::Connect("127.0.0.1", port, 1.0, &why));
  EXPECT_NE(why.find("Connection refused"), std::string::npos) << why;
  try {
    LineListener bad("not-an-address", 1, "--frontseat");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--frontseat = not-an-address:1: ", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace auvmap
