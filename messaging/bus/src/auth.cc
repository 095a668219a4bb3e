#include "grtc/messaging/auth.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sodium.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "grtc/common/errors.h"

namespace grtc::msg {

static_assert(kKeyBytes == crypto_auth_KEYBYTES, "crypto_auth takes a 32-byte key");
static_assert(kMacBytes == crypto_auth_BYTES, "crypto_auth makes a 32-byte code");
static_assert(kTagMagic.size() == 8);

namespace {

void initSodium() {
  if (sodium_init() < 0) throw std::runtime_error("libsodium could not be initialised");
}

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

const uint8_t* bytesOf(const void* p) { return static_cast<const uint8_t*>(p); }

bool hasTag(const void* data, size_t size) {
  return size >= kTagBytes && std::memcmp(bytesOf(data) + size - kTagBytes, kTagMagic.data(), kTagMagic.size()) == 0;
}

}  // namespace

LabKey::~LabKey() { sodium_memzero(bytes_.data(), bytes_.size()); }

LabKey LabKey::fromBytes(const std::array<uint8_t, kKeyBytes>& bytes) {
  initSodium();
  LabKey k;
  k.bytes_ = bytes;
  return k;
}

LabKey LabKey::generate() {
  initSodium();
  LabKey k;
  randombytes_buf(k.bytes_.data(), k.bytes_.size());
  return k;
}

LabKey LabKey::fromFile(const std::string& path) {
  initSodium();
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError(fmt::format("lab key {}: cannot open ({})", path, std::strerror(errno)));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw InputError(fmt::format("lab key {}: cannot stat ({})", path, std::strerror(errno)));
  if (!S_ISREG(st.st_mode)) throw InputError(fmt::format("lab key {}: not a regular file", path));
  if ((st.st_mode & 077) != 0)
    throw InputError(fmt::format("lab key {}: mode {:04o}, must be 0600 or stricter (chmod 600 {})", path,
                                 st.st_mode & 07777, path));
  // One line of 64 hex digits, an optional newline: at most 66 bytes are read.
  char text[80];
  size_t n = 0;
  while (n < sizeof text) {
    const ssize_t r = ::read(fd, text + n, sizeof text - n);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw InputError(fmt::format("lab key {}: cannot read ({})", path, std::strerror(errno)));
    if (r == 0) break;
    n += static_cast<size_t>(r);
  }
  struct Wipe {
    char* p;
    size_t n;
    ~Wipe() { sodium_memzero(p, n); }
  } wipe{text, sizeof text};
  constexpr size_t kDigits = 2 * kKeyBytes;
  if (n == sizeof text)
    throw InputError(fmt::format("lab key {}: longer than one line of {} hex digits", path, kDigits));
  size_t len = n;
  if (len > 0 && text[len - 1] == '\n') --len;
  if (len > 0 && text[len - 1] == '\r') --len;
  for (size_t i = 0; i < len; ++i) {
    if (text[i] == '\n')
      throw InputError(fmt::format("lab key {}: more than one line (expected one line of {} hex digits)", path, kDigits));
    if (hexValue(text[i]) < 0)  // its position only: never the character, which could be part of the key
      throw InputError(fmt::format("lab key {}: character {} is not a hex digit (expected one line of {} hex digits)",
                                   path, i + 1, kDigits));
  }
  if (len != kDigits)
    throw InputError(fmt::format("lab key {}: {} hex digits, expected {} ({} bytes)", path, len, kDigits, kKeyBytes));
  LabKey k;
  for (size_t i = 0; i < kKeyBytes; ++i)
    k.bytes_[i] = static_cast<uint8_t>(hexValue(text[2 * i]) << 4 | hexValue(text[2 * i + 1]));
  return k;
}

void LabKey::writeFile(const std::string& path, bool overwrite) const {
  const int flags = O_WRONLY | O_CREAT | O_CLOEXEC | (overwrite ? O_TRUNC : O_EXCL);
  const int fd = ::open(path.c_str(), flags, 0600);
  if (fd < 0)
    throw InputError(fmt::format("lab key {}: cannot create ({}{})", path, std::strerror(errno),
                                 errno == EEXIST ? "; not overwritten" : ""));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  if (::fchmod(fd, 0600) != 0)  // an existing file overwritten keeps its mode otherwise
    throw InputError(fmt::format("lab key {}: cannot set mode 0600 ({})", path, std::strerror(errno)));
  char text[2 * kKeyBytes + 2];
  struct Wipe {
    char* p;
    size_t n;
    ~Wipe() { sodium_memzero(p, n); }
  } wipe{text, sizeof text};
  sodium_bin2hex(text, sizeof text - 1, bytes_.data(), bytes_.size());
  text[2 * kKeyBytes] = '\n';
  const size_t want = 2 * kKeyBytes + 1;
  size_t done = 0;
  while (done < want) {
    const ssize_t w = ::write(fd, text + done, want - done);
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) throw InputError(fmt::format("lab key {}: cannot write ({})", path, std::strerror(errno)));
    done += static_cast<size_t>(w);
  }
  if (::fsync(fd) != 0) throw InputError(fmt::format("lab key {}: cannot write ({})", path, std::strerror(errno)));
}

std::array<uint8_t, kMacBytes> LabKey::mac(std::string_view channel, const void* data, size_t size) const {
  crypto_auth_hmacsha512256_state st;
  crypto_auth_hmacsha512256_init(&st, bytes_.data(), bytes_.size());
  crypto_auth_hmacsha512256_update(&st, reinterpret_cast<const unsigned char*>(channel.data()), channel.size());
  const unsigned char separator = 0;
  crypto_auth_hmacsha512256_update(&st, &separator, 1);
  crypto_auth_hmacsha512256_update(&st, bytesOf(data), size);
  std::array<uint8_t, kMacBytes> out{};
  crypto_auth_hmacsha512256_final(&st, out.data());
  sodium_memzero(&st, sizeof st);
  return out;
}

std::vector<uint8_t> signDatagram(const LabKey& key, std::string_view channel, const void* encoding, size_t size) {
  std::vector<uint8_t> out(size + kTagBytes);
  if (size) std::memcpy(out.data(), encoding, size);
  std::memcpy(out.data() + size, kTagMagic.data(), kTagMagic.size());
  const auto code = key.mac(channel, encoding, size);
  std::memcpy(out.data() + size + kTagMagic.size(), code.data(), code.size());
  return out;
}

size_t untaggedSize(const void* data, size_t size) { return hasTag(data, size) ? size - kTagBytes : size; }

std::string authProblem(const LabKey& key, std::string_view channel, const void* data, size_t size) {
  if (!hasTag(data, size)) return "no authentication code";
  const size_t payload = size - kTagBytes;
  const auto expected = key.mac(channel, data, payload);
  if (crypto_verify_32(expected.data(), bytesOf(data) + payload + kTagMagic.size()) != 0)
    return "wrong authentication code";
  return "";
}

BusAuth labAuth(const std::string& key_file) {
  std::string path = key_file;
  if (path.empty())
    if (const char* env = std::getenv("GRTC_KEY_FILE")) path = env;
  BusAuth auth;
  auth.announce = true;
  if (path.empty()) return auth;
  auth.key = std::make_shared<const LabKey>(LabKey::fromFile(path));
  auth.key_file = path;
  return auth;
}

void announceAuth(const BusAuth& auth) {
  if (!auth.key)
    spdlog::warn("no lab key: messages are not authenticated (--key FILE or GRTC_KEY_FILE)");
  else
    spdlog::info("lab key {}: messages signed and checked", auth.key_file);
}

}  // namespace grtc::msg
