#include "filmdem/text_input.hpp"

#include <zlib.h>

#include <cerrno>
#include <cstring>
#include <iostream>
#include <iterator>

#include "filmdem/error.hpp"

namespace filmdem {
namespace {

bool is_gzip(const std::vector<char>& b) {
  return b.size() >= 2 && static_cast<unsigned char>(b[0]) == 0x1f &&
         static_cast<unsigned char>(b[1]) == 0x8b;
}

std::vector<char> gunzip(const std::vector<char>& in, const std::string& name) {
  z_stream z{};
  if (inflateInit2(&z, 16 + MAX_WBITS) != Z_OK) throw DataError(name + ": cannot decompress");
  std::vector<char> out;
  char chunk[1 << 16];
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  int rc = Z_OK;
  while (rc != Z_STREAM_END) {
    z.next_out = reinterpret_cast<Bytef*>(chunk);
    z.avail_out = sizeof chunk;
    rc = inflate(&z, Z_NO_FLUSH);
    if (rc != Z_OK && rc != Z_STREAM_END) {
      inflateEnd(&z);
      throw DataError(name + ": corrupt gzip data");
    }
    out.insert(out.end(), chunk, chunk + (sizeof chunk - z.avail_out));
    if (rc == Z_OK && z.avail_in == 0 && z.avail_out != 0) {
      inflateEnd(&z);
      throw DataError(name + ": truncated gzip data");
    }
  }
  inflateEnd(&z);
  return out;
}

std::vector<char> read_stdin() {
  return std::vector<char>(std::istreambuf_iterator<char>(std::cin),
                           std::istreambuf_iterator<char>());
}

}  // namespace

struct TextInput::Source {
  gzFile file = nullptr;     // a file, compressed or not (zlib reads plain files as they are)
  std::vector<char> memory;  // or text in memory
  std::size_t at = 0;
  ~Source() {
    if (file) gzclose(file);
  }
};

TextInput::TextInput(const std::string& path)
    : source_(std::make_unique<Source>()), name_(path == "-" ? "<stdin>" : path) {
  if (path == "-") {
    std::vector<char> b = read_stdin();
    source_->memory = is_gzip(b) ? gunzip(b, name_) : std::move(b);
    return;
  }
  source_->file = gzopen(path.c_str(), "rb");
  if (!source_->file) throw DataError(path + ": cannot open: " + std::strerror(errno));
  gzbuffer(source_->file, 1 << 17);
}

TextInput::TextInput(const std::vector<char>& bytes, const std::string& name)
    : source_(std::make_unique<Source>()), name_(name) {
  source_->memory = is_gzip(bytes) ? gunzip(bytes, name) : bytes;
}

TextInput::~TextInput() = default;

bool TextInput::getline(std::string& line) {
  line.clear();
  Source& s = *source_;
  if (!s.file) {
    if (s.at >= s.memory.size()) return false;
    const char* begin = s.memory.data() + s.at;
    const void* nl = std::memchr(begin, '\n', s.memory.size() - s.at);
    const std::size_t len = nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - begin)
                               : s.memory.size() - s.at;
    line.assign(begin, len);
    s.at += len + (nl ? 1 : 0);
  } else {
    char buf[4096];
    bool any = false;
    while (gzgets(s.file, buf, sizeof buf)) {
      any = true;
      line += buf;
      if (!line.empty() && line.back() == '\n') break;
    }
    int err = 0;
    const char* msg = gzerror(s.file, &err);
    if (err != Z_OK && err != Z_STREAM_END) throw DataError(name_ + ": read error: " + msg);
    if (!any) return false;
    if (!line.empty() && line.back() == '\n') line.pop_back();
  }
  if (!line.empty() && line.back() == '\r') line.pop_back();
  ++line_number_;
  return true;
}

std::string sniff(const std::string& path, std::vector<char>* stdin_bytes, std::size_t bytes) {
  if (path == "-") {
    std::vector<char> b = read_stdin();
    std::vector<char> text = is_gzip(b) ? gunzip(b, "<stdin>") : b;
    if (stdin_bytes) *stdin_bytes = std::move(b);
    return std::string(text.data(), std::min(bytes, text.size()));
  }
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) throw DataError(path + ": cannot open: " + std::strerror(errno));
  std::string head(bytes, '\0');
  const int n = gzread(f, head.data(), static_cast<unsigned>(bytes));
  gzclose(f);
  head.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  return head;
}

}  // namespace filmdem
