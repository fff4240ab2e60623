#include <gtest/gtest.h>

#include "ldv/drivers/transport.h"

namespace ldv::drivers {
namespace {

TEST(Transport, PipeCarriesBytesBothWaysAndTimesOut) {
  auto [a, b] = make_pipe_pair("test pipe");
  ASSERT_TRUE(a->write(std::string("hello\n")).ok());
  FrameReader reader('\n');
  auto frame = reader.next(*b, 1.0);
  ASSERT_TRUE(frame.ok()) << frame.status().to_string();
  EXPECT_EQ(to_string(*frame), "hello\n");
  auto none = reader.next(*b, 0.01);
  EXPECT_EQ(none.status().code(), StatusCode::timeout);
  a->close();
  EXPECT_EQ(b->read_some(10, 0.01).status().code(), StatusCode::disconnected);
}

TEST(Transport, FrameReaderSplitsKeepsPartialAndDrains) {
  auto [a, b] = make_pipe_pair();
  ASSERT_TRUE(a->write(std::string("one\ntw")).ok());
  FrameReader reader('\n');
  EXPECT_EQ(to_string(*reader.next(*b, 0.5)), "one\n");
  EXPECT_EQ(reader.next(*b, 0.01).status().code(), StatusCode::timeout);
  EXPECT_EQ(reader.pending_bytes(), 2u);
  ASSERT_TRUE(a->write(std::string("o\n")).ok());
  EXPECT_EQ(to_string(*reader.next(*b, 0.5)), "two\n");
  ASSERT_TRUE(a->write(std::string("stale\npart")).ok());
  EXPECT_EQ(reader.drain(*b, 0.02, 0.5), 10u);
  EXPECT_EQ(reader.pending_bytes(), 0u);
}

TEST(Transport, FrameReaderRejectsEndlessFrames) {
  auto [a, b] = make_pipe_pair();
  ASSERT_TRUE(a->write(std::string(100, 'x')).ok());
  FrameReader reader('\n', 64);
  EXPECT_EQ(reader.next(*b, 0.2).status().code(), StatusCode::protocol_error);
}

TEST(Transport, PseudoTerminalWorksAsASerialPort) {
  auto master = PtyMaster::open();
  ASSERT_TRUE(master.ok()) << master.status().to_string();
  auto port = open_serial({(*master)->slave_path(), 115200});
  ASSERT_TRUE(port.ok()) << port.status().to_string();
  const Bytes binary{0x81, 0x09, 0x06, 0x12, 0xFF, 0x0D, 0x0A, 0x00};
  ASSERT_TRUE((*port)->write(binary).ok());
  Bytes got;
  while (got.size() < binary.size()) {
    auto r = (*master)->read_some(64, 1.0);
    ASSERT_TRUE(r.ok()) << r.status().to_string();
    got.insert(got.end(), r->begin(), r->end());
  }
  EXPECT_EQ(hex(got), hex(binary));  // raw mode: no CR/LF translation, no echo
  ASSERT_TRUE((*master)->write(std::string("* 12\r\n")).ok());
  FrameReader reader('\n');
  EXPECT_EQ(to_string(*reader.next(**port, 1.0)), "* 12\r\n");
  EXPECT_EQ((*port)->read_some(8, 0.02).status().code(), StatusCode::timeout);
}

TEST(Transport, SerialRefusesMissingDeviceAndOddBaud) {
  EXPECT_EQ(open_serial({"/dev/does-not-exist", 9600}).status().code(), StatusCode::disconnected);
  auto master = PtyMaster::open();
  ASSERT_TRUE(master.ok());
  EXPECT_EQ(open_serial({(*master)->slave_path(), 12345}).status().code(),
            StatusCode::invalid_argument);
}

TEST(Transport, TcpLoopbackConnectsReadsAndReconnects) {
  auto server = TcpServer::listen(0);
  ASSERT_TRUE(server.ok()) << server.status().to_string();
  (*server)->set_on_connect("hello\r\n");
  auto client = open_tcp("127.0.0.1", (*server)->port(), 1.0);
  ASSERT_TRUE(client.ok()) << client.status().to_string();
  ASSERT_TRUE((*client)->write(std::string("PP ")).ok());
  auto r = (*server)->read_some(64, 1.0);  // accepts, greets, reads
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(to_string(*r), "PP ");
  FrameReader reader('\n');
  EXPECT_EQ(to_string(*reader.next(**client, 1.0)), "hello\r\n");
  (*server)->drop_client();
  EXPECT_EQ((*client)->read_some(8, 1.0).status().code(), StatusCode::disconnected);
  EXPECT_FALSE((*client)->is_open());
  ASSERT_TRUE((*client)->reopen().ok());
  ASSERT_TRUE((*client)->write(std::string("TP ")).ok());
  auto r2 = (*server)->read_some(64, 1.0);
  ASSERT_TRUE(r2.ok()) << r2.status().to_string();
  EXPECT_EQ(to_string(*r2), "TP ");
}

TEST(Transport, UdpLoopbackKeepsDatagrams) {
  auto server = UdpServer::bind(0);
  ASSERT_TRUE(server.ok()) << server.status().to_string();
  auto client = open_udp("127.0.0.1", (*server)->port());
  ASSERT_TRUE(client.ok()) << client.status().to_string();
  EXPECT_TRUE((*client)->is_datagram());
  ASSERT_TRUE((*client)->write(Bytes{1, 2, 3}).ok());
  ASSERT_TRUE((*client)->write(Bytes{4, 5}).ok());
  auto d1 = (*server)->read_some(65536, 1.0);
  auto d2 = (*server)->read_some(65536, 1.0);
  ASSERT_TRUE(d1.ok() && d2.ok());
  EXPECT_EQ(hex(*d1), "01 02 03");
  EXPECT_EQ(hex(*d2), "04 05");
  ASSERT_TRUE((*server)->write(Bytes{9, 9}).ok());
  auto back = (*client)->read_some(65536, 1.0);
  ASSERT_TRUE(back.ok()) << back.status().to_string();
  EXPECT_EQ(hex(*back), "09 09");
}

}  // namespace
}  // namespace ldv::drivers
