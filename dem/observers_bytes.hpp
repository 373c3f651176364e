// Byte (de)serialisation for the observers' checkpoints: raw little-endian copies of
// trivially copyable values, so a restored state is bit-identical (same build and machine:
// the SPEC's restart guarantee). Every read is bounds-checked and a short or foreign buffer
// is a RunError, never undefined behaviour.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "core/errors.hpp"

namespace bedwave::dem {

class ByteWriter {
  public:
    template <class T>
    void put(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
        bytes_.insert(bytes_.end(), p, p + sizeof(T));
    }
    template <class T>
    void put_vector(const std::vector<T>& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        put<std::uint64_t>(v.size());
        const auto* p = reinterpret_cast<const std::uint8_t*>(v.data());
        bytes_.insert(bytes_.end(), p, p + v.size() * sizeof(T));
    }
    void put_bytes(const std::vector<std::uint8_t>& v) { put_vector(v); }
    std::vector<std::uint8_t> take() { return std::move(bytes_); }

  private:
    std::vector<std::uint8_t> bytes_;
};

class ByteReader {
  public:
    ByteReader(const std::vector<std::uint8_t>& bytes, std::string what)
        : bytes_(bytes), what_(std::move(what)) {}
    template <class T>
    T get() {
        static_assert(std::is_trivially_copyable_v<T>);
        need(sizeof(T));
        T v;
        std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
        pos_ += sizeof(T);
        return v;
    }
    template <class T>
    std::vector<T> get_vector() {
        const auto n = get<std::uint64_t>();
        if (n > (bytes_.size() - pos_) / sizeof(T)) fail();
        std::vector<T> v(static_cast<std::size_t>(n));
        std::memcpy(v.data(), bytes_.data() + pos_, v.size() * sizeof(T));
        pos_ += v.size() * sizeof(T);
        return v;
    }
    bool done() const { return pos_ == bytes_.size(); }
    [[noreturn]] void fail() const {
        throw RunError("checkpoint: " + what_ + " state is truncated or does not match this run");
    }

  private:
    void need(std::size_t n) const {
        if (bytes_.size() - pos_ < n) fail();
    }
    const std::vector<std::uint8_t>& bytes_;
    std::string what_;
    std::size_t pos_ = 0;
};

}  // namespace bedwave::dem
