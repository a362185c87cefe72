#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>

#include "stoft/runtime/operator.h"

namespace stoft::runtime {
namespace {

TEST(Operator, JsonCommands) {
  std::string why;
  auto c = parse_operator_json(R"({"cmd": "walk", "vx": 0.5, "vy": -0.1, "yaw": 0.2})", &why);
  ASSERT_TRUE(c) << why;
  EXPECT_EQ(c->action, OperatorAction::walk);
  EXPECT_DOUBLE_EQ(c->vx, 0.5);
  EXPECT_DOUBLE_EQ(c->vy, -0.1);
  EXPECT_DOUBLE_EQ(c->yaw_rate, 0.2);
  c = parse_operator_json(R"({"cmd": "kick", "ball": [0.3, -0.1, 0.11], "target": [3, 0, 0.3]})", &why);
  ASSERT_TRUE(c) << why;
  EXPECT_EQ(c->action, OperatorAction::kick);
  EXPECT_DOUBLE_EQ(c->ball.y(), -0.1);
  EXPECT_DOUBLE_EQ(c->target.x(), 3.0);
  EXPECT_EQ(parse_operator_json(R"({"cmd": "estop"})", &why)->action, OperatorAction::estop);

  EXPECT_FALSE(parse_operator_json("not json", &why));
  EXPECT_FALSE(parse_operator_json(R"({"cmd": "fly"})", &why));
  EXPECT_NE(why.find("fly"), std::string::npos);
  EXPECT_FALSE(parse_operator_json(R"({"cmd": "walk", "vx": 50})", &why));
  EXPECT_NE(why.find("vx"), std::string::npos);
  EXPECT_FALSE(parse_operator_json(R"({"cmd": "stand", "vx": 0.1})", &why));
  EXPECT_NE(why.find("vx"), std::string::npos);
  EXPECT_FALSE(parse_operator_json(R"({"cmd": "kick", "ball": [1, 2]})", &why));
  EXPECT_NE(why.find("ball"), std::string::npos);
}

TEST(Operator, ScriptLinesAndErrors) {
  const std::string path = ::testing::TempDir() + "stoft_script_test.txt";
  {
    std::ofstream out(path);
    out << "# a run\n0 stand\n\n2.5 walk 0.5 0 0   # forward\n4 kick 0.3 -0.1 0.11 3 0 0.3\n6 stop\n";
  }
  std::string why;
  auto script = load_script(path, &why);
  ASSERT_TRUE(script) << why;
  ASSERT_EQ(script->size(), 4u);
  EXPECT_EQ((*script)[1].action, OperatorAction::walk);
  EXPECT_DOUBLE_EQ((*script)[1].time, 2.5);
  EXPECT_DOUBLE_EQ((*script)[1].vx, 0.5);
  EXPECT_EQ((*script)[3].action, OperatorAction::stop);
  {
    std::ofstream out(path);
    out << "0 stand\n3 walk 0.5 0\n";
  }
  EXPECT_FALSE(load_script(path, &why));
  EXPECT_EQ(why, "--script: " + path + ":2: walk takes 3 numbers");
  {
    std::ofstream out(path);
    out << "3 stand\n1 stop\n";
  }
  EXPECT_FALSE(load_script(path, &why));
  EXPECT_EQ(why, "--script: " + path + ":2: times must not decrease");
  std::remove(path.c_str());
}

TEST(Operator, ServerHandsOverTheNewestCommandOnce) {
  OperatorServer server;
  const int port = 30000 + static_cast<int>(::getpid() % 20000);
  std::string why;
  ASSERT_TRUE(server.start(port, &why)) << why;
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  for (const char* text : {"{\"cmd\": \"fly\"}", "{\"cmd\": \"walk\", \"vx\": 0.25}"}) {
    ::sendto(fd, text, std::strlen(text), 0, reinterpret_cast<const sockaddr*>(&a), sizeof a);
  }
  ::close(fd);
  OperatorCommand c;
  bool got = false;
  for (int i = 0; i < 400 && !got; ++i) {
    got = server.poll(&c);
    if (!got) ::usleep(5000);
  }
  ASSERT_TRUE(got);
  EXPECT_EQ(c.action, OperatorAction::walk);
  EXPECT_DOUBLE_EQ(c.vx, 0.25);
  EXPECT_FALSE(server.poll(&c));  // taken once
  EXPECT_EQ(server.refused(), 1);
  EXPECT_EQ(server.received(), 1);
  server.stop();
}

}  // namespace
}  // namespace stoft::runtime
