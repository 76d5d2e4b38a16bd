#pragma once
/// @file
/// Byte sinks: where a writer's bytes go, through a fixed buffer, so a file of gigabytes is written without
/// ever holding it in memory (the full pockmarks survey writes 3.3 GB; as strings they were a large part of
/// the run's page faults, docs/scenarios.md).
///
/// `ByteSink::Write` copies into the buffer (inlined, no call per value); a full buffer goes to `Flush`:
/// `StringSink` appends it to a string (what the `...ToBinary` string functions use, so both paths give the
/// same bytes), `FileSink` writes it to `<path>.tmp`, which `Close()` renames to `<path>`: a file that was not
/// closed (an exception on the way) is removed, never left looking complete.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace seatwin::sim {

/// A buffered destination of bytes. Not copyable; one writer thread.
class ByteSink {
 public:
  virtual ~ByteSink() = default;
  ByteSink(const ByteSink&) = delete;
  ByteSink& operator=(const ByteSink&) = delete;

  /// Appends n bytes.
  void Write(const void* p, std::size_t n) {
    const char* c = static_cast<const char*>(p);
    // (the buffer always goes out whole: a file sink writes it as aligned blocks)
    while (n > capacity_ - used_) {
      const std::size_t part = capacity_ - used_;
      std::memcpy(buffer_ + used_, c, part);
      used_ = capacity_;
      Flush(buffer_, used_);
      used_ = 0;
      c += part;
      n -= part;
    }
    if (n > 0) std::memcpy(buffer_ + used_, c, n);  // (an empty vector's data() may be null)
    used_ += n;
  }
  /// Appends the bytes of one trivially copyable value (host order: little-endian on every target).
  template <class T>
  void Put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    Write(&v, sizeof(T));
  }
  /// Appends a vector's elements.
  template <class T>
  void PutArray(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    Write(v.data(), v.size() * sizeof(T));
  }

 protected:
  /// A buffer of `capacity` bytes aligned to `alignment` (a power of two).
  ByteSink(std::size_t capacity, std::size_t alignment);
  /// Receives the buffer, in order: whole (`capacity()` bytes) except for the last block before `Drain`.
  virtual void Flush(const char* p, std::size_t n) = 0;
  /// Hands the buffered bytes (possibly a partial block) to `Flush`.
  void Drain() {
    if (used_ > 0) Flush(buffer_, used_);
    used_ = 0;
  }
  std::size_t capacity() const { return capacity_; }

 private:
  std::unique_ptr<char[]> storage_;
  char* buffer_ = nullptr;
  std::size_t capacity_ = 0, used_ = 0;
};

/// Bytes appended to a string (`Take()` returns them).
class StringSink final : public ByteSink {
 public:
  StringSink() : ByteSink(std::size_t{1} << 16, 64) {}
  /// Reserves room for the expected total.
  void Reserve(std::size_t bytes) { out_.reserve(bytes); }
  /// The bytes written so far; the sink is then empty.
  std::string Take() {
    Drain();
    return std::move(out_);
  }

 private:
  void Flush(const char* p, std::size_t n) override { out_.append(p, n); }
  std::string out_;
};

/// A write fault injected into one file (tests of every writer's error path, docs/reliability.md), read from
/// the environment variable `SEATWIN_FAULT_INJECT=<file>:<fault>` when a FileSink opens: `<file>` is the end of
/// the file's path (`manifest.json`, `sensors/mbes/pings.bin`, a whole path; `*` is every file), `<fault>` one of
///   - `after=N`: the file takes N bytes, then every write fails with ENOSPC (a full disk; N = 0: nothing);
///   - `flush=K`: the K-th buffer handed to the file (K >= 1; 4 MiB blocks, the last one partial, at `Close()`
///     for a small file) fails with ENOSPC, nothing of it written;
///   - `close`: every byte is written, then close(2) reports ENOSPC (an NFS or delayed-allocation error).
/// The sink then fails as on the real error (an InputError naming the file, the temporary removed). Unset (the
/// normal case) nothing is injected.
struct SinkFault {
  enum class Kind { kNone, kAfterBytes, kFlush, kClose };
  Kind kind = Kind::kNone;
  std::uint64_t n = 0;  ///< kAfterBytes: the bytes the file takes; kFlush: the failing flush, from 1
};

/// The fault `spec` (the variable's value, see SinkFault) injects into the file at `path`: kNone when
/// `spec` is empty or names another file.
/// @throws InputError (naming SEATWIN_FAULT_INJECT) when `spec` is malformed.
SinkFault SinkFaultFor(const std::string& spec, const std::filesystem::path& path);

/// Bytes written to a file, atomically: into `<path>.tmp`, renamed to `<path>` by `Close()`.
///
/// Files beyond one buffer (4 MiB) are written with O_DIRECT where the file system allows it: on the
/// 2-core VMs we run on, copying through the page cache cost ≈ 2 s of system CPU per GB written (dd,
/// 2026-12-14), direct I/O ≈ 0.2 s. Smaller files, and the last partial block, go through the page cache.
/// @throws InputError (naming the file) when it cannot be opened, written or renamed (or a SinkFault of
/// `SEATWIN_FAULT_INJECT` fails it).
class FileSink final : public ByteSink {
 public:
  /// Opens `<path>.tmp` (parent folders are created).
  explicit FileSink(std::filesystem::path path);
  /// Removes the temporary file when `Close()` was not reached.
  ~FileSink() override;
  /// Writes what is buffered, closes and renames into place.
  void Close();

 private:
  void Flush(const char* p, std::size_t n) override;
  void WriteAll(const char* p, std::size_t n);
  void SetDirect(bool on);
  /// write(2), or the injected fault's failure (errno ENOSPC)
  long SystemWrite(const char* p, std::size_t n, bool failing_flush);
  std::filesystem::path path_, tmp_;
  int fd_ = -1;
  bool direct_ = false;
  SinkFault fault_;
  std::uint64_t written_ = 0, flushes_ = 0;
};

/// Writes `content` to `path` atomically (through `<path>.tmp`, as FileSink).
void WriteFileAtomically(const std::filesystem::path& path, const std::string& content);

}  // namespace seatwin::sim
