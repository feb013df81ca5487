// Key files: round trip, permissions, kinds, malformed contents.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

extern "C" {
#include "pcc_key_file.h"
}

namespace {

std::string TempPath(const char* name) {
  const std::string dir = ::testing::TempDir() + "pcc_key_file_test_" + std::to_string(getpid());
  mkdir(dir.c_str(), 0700);
  const std::string p = dir + "/" + name;
  unlink(p.c_str());
  return p;
}

void WriteText(const std::string& path, const std::string& text, mode_t mode) {
  unlink(path.c_str());
  std::ofstream(path) << text;
  chmod(path.c_str(), mode);
}

TEST(KeyFile, WrittenKeyReadsBackWithItsModes) {
  uint8_t key[PCC_KEY_LEN], back[PCC_KEY_LEN];
  for (int i = 0; i < PCC_KEY_LEN; ++i) key[i] = static_cast<uint8_t>(37 * i + 1);
  char why[PCC_KEY_WHY_LEN];
  const std::string p = TempPath("hmac.key"), q = TempPath("sign.pub");
  ASSERT_EQ(pcc_key_file_write(p.c_str(), PCC_KEY_HMAC, key, why, sizeof why), PCC_KEY_OK) << why;
  ASSERT_EQ(pcc_key_file_read(p.c_str(), PCC_KEY_HMAC, back, why, sizeof why), PCC_KEY_OK) << why;
  EXPECT_EQ(std::memcmp(key, back, sizeof key), 0);
  struct stat st;
  ASSERT_EQ(stat(p.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  ASSERT_EQ(pcc_key_file_write(q.c_str(), PCC_KEY_SIGN_PUBLIC, key, why, sizeof why), PCC_KEY_OK) << why;
  ASSERT_EQ(stat(q.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);
  EXPECT_EQ(pcc_key_file_read(q.c_str(), PCC_KEY_SIGN_PUBLIC, back, why, sizeof why), PCC_KEY_OK) << why;
  // never overwritten
  EXPECT_EQ(pcc_key_file_write(p.c_str(), PCC_KEY_HMAC, key, why, sizeof why), PCC_KEY_ERR_IO);
  EXPECT_NE(std::strstr(why, "cannot create"), nullptr) << why;
}

TEST(KeyFile, SecretOpenToGroupOrOthersIsRefused) {
  const std::string p = TempPath("open.key");
  const std::string line = "pcc-hmac-sha256 " + std::string(64, 'a') + "\n";
  uint8_t key[PCC_KEY_LEN];
  char why[PCC_KEY_WHY_LEN];
  for (mode_t mode : {0640, 0604, 0620, 0602, 0660, 0644}) {
    WriteText(p, line, mode);
    EXPECT_EQ(pcc_key_file_read(p.c_str(), PCC_KEY_HMAC, key, why, sizeof why), PCC_KEY_ERR_PERMISSIONS) << mode;
    EXPECT_NE(std::strstr(why, "chmod 600"), nullptr) << why;
    EXPECT_EQ(std::strchr(why, '\n'), nullptr);
  }
  WriteText(p, line, 0400);
  EXPECT_EQ(pcc_key_file_read(p.c_str(), PCC_KEY_HMAC, key, why, sizeof why), PCC_KEY_OK) << why;
  EXPECT_EQ(key[0], 0xaa);
  // a public key may be read by all, not changed by them
  WriteText(p, "pcc-ed25519-public " + std::string(64, '0') + "\n", 0644);
  EXPECT_EQ(pcc_key_file_read(p.c_str(), PCC_KEY_SIGN_PUBLIC, key, why, sizeof why), PCC_KEY_OK) << why;
  WriteText(p, "pcc-ed25519-public " + std::string(64, '0') + "\n", 0666);
  EXPECT_EQ(pcc_key_file_read(p.c_str(), PCC_KEY_SIGN_PUBLIC, key, why, sizeof why), PCC_KEY_ERR_PERMISSIONS);
  // a symbolic link is not followed
  const std::string l = TempPath("link.key");
  WriteText(p, line, 0600);
  ASSERT_EQ(symlink(p.c_str(), l.c_str()), 0);
  EXPECT_EQ(pcc_key_file_read(l.c_str(), PCC_KEY_HMAC, key, why, sizeof why), PCC_KEY_ERR_IO);
}

TEST(KeyFile, MalformedOrOtherKindIsRefused) {
  const std::string p = TempPath("bad.key");
  uint8_t key[PCC_KEY_LEN];
  char why[PCC_KEY_WHY_LEN];
  const std::string hex(64, 'b');
  for (const std::string& text : {std::string(""), "pcc-ed25519-secret " + hex, "pcc-hmac-sha256 " + hex.substr(2),
                                  "pcc-hmac-sha256 " + hex + "00", "pcc-hmac-sha256 " + hex.substr(1) + "g",
                                  "pcc-hmac-sha256 " + hex + "\npcc-hmac-sha256 " + hex, "pcc-hmac-sha256" + hex,
                                  std::string("pcc-hmac-sha256 ") + std::string(1, '\0') + hex}) {
    WriteText(p, text, 0600);
    EXPECT_EQ(pcc_key_file_read(p.c_str(), PCC_KEY_HMAC, key, why, sizeof why), PCC_KEY_ERR_FORMAT) << text;
    EXPECT_NE(std::strstr(why, "expected one line 'pcc-hmac-sha256'"), nullptr) << why;
  }
  WriteText(p, "# lab key\n\n  pcc-hmac-sha256\t" + hex + "  \r\n# end\n", 0600);
  EXPECT_EQ(pcc_key_file_read(p.c_str(), PCC_KEY_HMAC, key, why, sizeof why), PCC_KEY_OK) << why;
  EXPECT_EQ(pcc_key_file_read("/nonexistent/k", PCC_KEY_HMAC, key, why, sizeof why), PCC_KEY_ERR_IO);
  EXPECT_EQ(pcc_key_file_read(p.c_str(), 7, key, why, sizeof why), PCC_KEY_ERR_ARG);
}

}  // namespace
