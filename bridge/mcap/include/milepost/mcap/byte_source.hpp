#pragma once
// Random-access bytes for the readers: a file read with pread, or a buffer in memory.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "milepost/mcap/records.hpp"

namespace milepost::mcap {

class ByteSource {
 public:
  virtual ~ByteSource() = default;
  virtual uint64_t size() const = 0;
  // Copies bytes [offset, offset + n) to `dst`; the range must lie within size().
  virtual void read(uint64_t offset, uint8_t* dst, size_t n) const = 0;

  Bytes read(uint64_t offset, size_t n) const;
};

class FileSource : public ByteSource {
 public:
  // Throws std::runtime_error naming the path when it cannot be opened.
  explicit FileSource(const std::string& path);
  ~FileSource() override;
  FileSource(const FileSource&) = delete;
  FileSource& operator=(const FileSource&) = delete;

  uint64_t size() const override { return size_; }
  void read(uint64_t offset, uint8_t* dst, size_t n) const override;
  using ByteSource::read;

 private:
  std::string path_;
  int fd_ = -1;
  uint64_t size_ = 0;
};

class BufferSource : public ByteSource {
 public:
  explicit BufferSource(Bytes data) : data_(std::move(data)) {}
  uint64_t size() const override { return data_.size(); }
  void read(uint64_t offset, uint8_t* dst, size_t n) const override;
  using ByteSource::read;

 private:
  Bytes data_;
};

}  // namespace milepost::mcap
