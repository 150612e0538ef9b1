#include "milepost/mcap/byte_source.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace milepost::mcap {

Bytes ByteSource::read(uint64_t offset, size_t n) const {
  Bytes out(n);
  if (n > 0) read(offset, out.data(), n);
  return out;
}

FileSource::FileSource(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    throw std::runtime_error("cannot read " + path + ": not a regular file");
  }
  size_ = static_cast<uint64_t>(st.st_size);
}

FileSource::~FileSource() {
  if (fd_ >= 0) ::close(fd_);
}

void FileSource::read(uint64_t offset, uint8_t* dst, size_t n) const {
  while (n > 0) {
    const ssize_t got = ::pread(fd_, dst, n, static_cast<off_t>(offset));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) {
      throw std::runtime_error("cannot read " + path_ + " at offset " + std::to_string(offset) + ": " +
                               (got == 0 ? "unexpected end of file" : std::strerror(errno)));
    }
    dst += got;
    offset += static_cast<uint64_t>(got);
    n -= static_cast<size_t>(got);
  }
}

void BufferSource::read(uint64_t offset, uint8_t* dst, size_t n) const {
  if (offset > data_.size() || n > data_.size() - offset) {
    throw std::out_of_range("BufferSource::read past the end");
  }
  std::memcpy(dst, data_.data() + offset, n);
}

}  // namespace milepost::mcap
