#include "sim/byte_sink.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <system_error>

#include "sim/assert.h"
#include "sim/error.h"

namespace seatwin::sim {

namespace fs = std::filesystem;

namespace {
constexpr std::size_t kFileBuffer = std::size_t{4} << 20;  // 4 MiB blocks
constexpr std::size_t kDirectAlign = 4096;                 // O_DIRECT: buffer, size and offset aligned

std::string ErrnoText() { return std::generic_category().message(errno); }
}  // namespace

ByteSink::ByteSink(std::size_t capacity, std::size_t alignment) : capacity_(capacity) {
  SEATWIN_DEMAND(capacity > 0 && alignment > 0 && (alignment & (alignment - 1)) == 0);
  storage_ = std::make_unique<char[]>(capacity + alignment);
  const auto at = reinterpret_cast<std::uintptr_t>(storage_.get());
  buffer_ = storage_.get() + ((alignment - at % alignment) % alignment);
}

FileSink::FileSink(fs::path path)
    : ByteSink(kFileBuffer, kDirectAlign), path_(std::move(path)), tmp_(path_.string() + ".tmp") {
  std::error_code ec;
  if (path_.has_parent_path()) fs::create_directories(path_.parent_path(), ec);
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError(FileLocation{path_.string()}, "cannot open file for writing: " + ErrnoText());
}

FileSink::~FileSink() {
  if (fd_ < 0) return;
  // not closed: an error on the way; nothing half-written stays
  ::close(fd_);
  std::error_code ec;
  fs::remove(tmp_, ec);
}

void FileSink::SetDirect(bool on) {
  const int flags = ::fcntl(fd_, F_GETFL);
  // (a file system without direct I/O refuses the flag: the page cache then)
  direct_ = flags >= 0 && ::fcntl(fd_, F_SETFL, on ? flags | O_DIRECT : flags & ~O_DIRECT) == 0 && on;
}

void FileSink::WriteAll(const char* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd_, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w < 0 && errno == EINVAL && direct_) {
      // direct I/O refused at write time: the rest through the page cache
      SetDirect(false);
      continue;
    }
    if (w <= 0) throw InputError(FileLocation{path_.string()}, "write failed: " + ErrnoText());
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}

void FileSink::Flush(const char* p, std::size_t n) {
  // whole aligned blocks directly (from the first full buffer on); a partial last block buffered
  const bool whole = n == capacity() && n % kDirectAlign == 0;
  if (whole != direct_) SetDirect(whole);
  WriteAll(p, n);
}

void FileSink::Close() {
  if (fd_ < 0) return;
  Drain();
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    std::error_code ec;
    fs::remove(tmp_, ec);
    throw InputError(FileLocation{path_.string()}, "write failed on close: " + ErrnoText());
  }
  std::error_code ec;
  fs::rename(tmp_, path_, ec);
  if (ec) throw InputError(FileLocation{path_.string()}, "cannot rename into place: " + ec.message());
}

void WriteFileAtomically(const fs::path& path, const std::string& content) {
  FileSink out(path);
  out.Write(content.data(), content.size());
  out.Close();
}

}  // namespace seatwin::sim
