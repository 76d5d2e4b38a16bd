#include "sim/byte_sink.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <system_error>

#include "sim/assert.h"
#include "sim/error.h"

namespace seatwin::sim {

namespace fs = std::filesystem;

namespace {
constexpr std::size_t kFileBuffer = std::size_t{4} << 20;  // 4 MiB blocks
constexpr std::size_t kDirectAlign = 4096;                 // O_DIRECT: buffer, size and offset aligned

std::string ErrnoText() { return std::generic_category().message(errno); }

constexpr const char* kFaultVariable = "SEATWIN_FAULT_INJECT";

[[noreturn]] void BadFaultSpec(const std::string& spec) {
  throw InputError(FileLocation{kFaultVariable},
                   "expected <file>:after=N, <file>:flush=K or <file>:close, found '" + spec + "'");
}

// the number after `prefix` in `fault`, or false
bool NumberAfter(const std::string& fault, const std::string& prefix, std::uint64_t* n) {
  if (fault.rfind(prefix, 0) != 0 || fault.size() == prefix.size()) return false;
  const char* end = fault.data() + fault.size();
  const auto [at, ec] = std::from_chars(fault.data() + prefix.size(), end, *n);
  return ec == std::errc() && at == end;
}

// whether the file at `path` is the one `file` names (the end of its path, whole components; `*`: any)
bool NamesFile(const std::string& file, const fs::path& path) {
  if (file == "*") return true;
  const std::string p = path.generic_string();
  if (p.size() < file.size() || p.compare(p.size() - file.size(), file.size(), file) != 0) return false;
  return p.size() == file.size() || p[p.size() - file.size() - 1] == '/';
}
}  // namespace

SinkFault SinkFaultFor(const std::string& spec, const fs::path& path) {
  if (spec.empty()) return {};
  const std::size_t colon = spec.rfind(':');
  if (colon == std::string::npos || colon == 0) BadFaultSpec(spec);
  const std::string file = spec.substr(0, colon), fault = spec.substr(colon + 1);
  SinkFault f;
  if (fault == "close") {
    f.kind = SinkFault::Kind::kClose;
  } else if (NumberAfter(fault, "after=", &f.n)) {
    f.kind = SinkFault::Kind::kAfterBytes;
  } else if (NumberAfter(fault, "flush=", &f.n) && f.n >= 1) {
    f.kind = SinkFault::Kind::kFlush;
  } else {
    BadFaultSpec(spec);
  }
  return NamesFile(file, path) ? f : SinkFault{};
}

ByteSink::ByteSink(std::size_t capacity, std::size_t alignment) : capacity_(capacity) {
  SEATWIN_DEMAND(capacity > 0 && alignment > 0 && (alignment & (alignment - 1)) == 0);
  storage_ = std::make_unique<char[]>(capacity + alignment);
  const auto at = reinterpret_cast<std::uintptr_t>(storage_.get());
  buffer_ = storage_.get() + ((alignment - at % alignment) % alignment);
}

FileSink::FileSink(fs::path path)
    : ByteSink(kFileBuffer, kDirectAlign), path_(std::move(path)), tmp_(path_.string() + ".tmp") {
  const char* spec = std::getenv(kFaultVariable);
  fault_ = SinkFaultFor(spec != nullptr ? spec : "", path_);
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

long FileSink::SystemWrite(const char* p, std::size_t n, bool failing_flush) {
  const bool full = fault_.kind == SinkFault::Kind::kAfterBytes && written_ >= fault_.n;
  if (failing_flush || full) {
    errno = ENOSPC;
    return -1;
  }
  if (fault_.kind == SinkFault::Kind::kAfterBytes) n = std::min<std::uint64_t>(n, fault_.n - written_);
  const ssize_t w = ::write(fd_, p, n);
  if (w > 0) written_ += static_cast<std::uint64_t>(w);
  return w;
}

void FileSink::WriteAll(const char* p, std::size_t n) {
  ++flushes_;
  const bool failing_flush = fault_.kind == SinkFault::Kind::kFlush && flushes_ == fault_.n;
  while (n > 0) {
    const ssize_t w = SystemWrite(p, n, failing_flush);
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
  int rc = ::close(fd);
  if (rc == 0 && fault_.kind == SinkFault::Kind::kClose) rc = -1, errno = ENOSPC;
  if (rc != 0) {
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
