#include "sonoservo/protocol_io/keyfile.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "test_random.hpp"

namespace sonoservo::protocol_io {
namespace {

namespace fs = std::filesystem;

class KeyFile : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/sonoservo-keytest-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir = tmpl;
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string path(const char* name) const { return (dir / name).string(); }
  void write(const std::string& p, const std::string& text, mode_t mode) {
    std::ofstream(p) << text;
    ::chmod(p.c_str(), mode);
  }
  fs::path dir;
};

TEST_F(KeyFile, WriteThenLoadRoundTripsWithMode0600) {
  const auto key = test::test_key();
  std::string err;
  ASSERT_TRUE(write_key_file(path("k"), key, false, err)) << err;
  struct stat st {};
  ASSERT_EQ(::stat(path("k").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600U);
  protocol::Key back{};
  ASSERT_TRUE(load_key_file(path("k"), back, err)) << err;
  EXPECT_EQ(back, key);
  EXPECT_FALSE(fs::exists(path("k.tmp")));
}

TEST_F(KeyFile, RefusesToOverwriteWithoutForce) {
  std::string err;
  ASSERT_TRUE(write_key_file(path("k"), test::test_key(), false, err));
  EXPECT_FALSE(write_key_file(path("k"), test::test_key(), false, err));
  EXPECT_NE(err.find("already exists"), std::string::npos) << err;
  EXPECT_TRUE(write_key_file(path("k"), test::test_key(), true, err)) << err;
}

TEST_F(KeyFile, MissingFileNamed) {
  protocol::Key k{};
  std::string err;
  EXPECT_FALSE(load_key_file(path("nope"), k, err));
  EXPECT_NE(err.find(path("nope")), std::string::npos);
  EXPECT_NE(err.find("does not exist"), std::string::npos) << err;
}

TEST_F(KeyFile, GroupOrOtherReadableRefused) {
  const std::string hex(64, 'a');
  for (mode_t mode : {0640, 0604, 0660, 0601}) {
    write(path("k"), hex + "\n", mode);
    protocol::Key k{};
    std::string err;
    EXPECT_FALSE(load_key_file(path("k"), k, err)) << std::oct << mode;
    EXPECT_NE(err.find("too open"), std::string::npos) << err;
    EXPECT_NE(err.find("chmod 600"), std::string::npos) << err;
  }
}

TEST_F(KeyFile, WrongSizeRefused) {
  for (const std::string& text : {std::string(62, 'a'), std::string(66, 'a'), std::string()}) {
    write(path("k"), text, 0600);
    protocol::Key k{};
    std::string err;
    EXPECT_FALSE(load_key_file(path("k"), k, err));
    EXPECT_NE(err.find("wrong size"), std::string::npos) << err;
  }
}

TEST_F(KeyFile, NonHexRefused) {
  std::string text(64, 'a');
  text[10] = 'z';
  write(path("k"), text, 0600);
  protocol::Key k{};
  std::string err;
  EXPECT_FALSE(load_key_file(path("k"), k, err));
  EXPECT_NE(err.find("not hexadecimal"), std::string::npos) << err;
}

TEST_F(KeyFile, DirectoryAndSymlinkRefused) {
  fs::create_directory(path("d"));
  ::chmod(path("d").c_str(), 0700);
  protocol::Key k{};
  std::string err;
  EXPECT_FALSE(load_key_file(path("d"), k, err));
  EXPECT_NE(err.find("not a regular file"), std::string::npos) << err;
  ASSERT_TRUE(write_key_file(path("real"), test::test_key(), false, err));
  fs::create_symlink(path("real"), path("link"));
  EXPECT_FALSE(load_key_file(path("link"), k, err));  // O_NOFOLLOW
}

TEST(KeyFingerprint, StableAndKeyDependent) {
  auto a = test::test_key();
  auto b = a;
  b[5] ^= 1;
  EXPECT_EQ(key_fingerprint(a), key_fingerprint(a));
  EXPECT_NE(key_fingerprint(a), key_fingerprint(b));
  EXPECT_EQ(key_fingerprint(a).size(), 16U);
}

}  // namespace
}  // namespace sonoservo::protocol_io
