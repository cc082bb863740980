#pragma once
// Line-by-line reading of text inputs: a file (gzip-compressed ones too, as LAMMPS' `dump
// custom/gz` writes them), or stdin when the path is "-". Shared by the text readers.
#include <memory>
#include <string>
#include <vector>

namespace filmdem {

class TextInput {
 public:
  // Opens `path` ("-": stdin); throws DataError naming the file when it cannot.
  explicit TextInput(const std::string& path);
  // Text already in memory (stdin that was sniffed first), decompressed if it is gzip.
  TextInput(const std::vector<char>& bytes, const std::string& name);
  ~TextInput();
  TextInput(const TextInput&) = delete;
  TextInput& operator=(const TextInput&) = delete;
  bool getline(std::string& line);  // without the newline; false at the end
  long line_number() const { return line_number_; }
  const std::string& name() const { return name_; }

 private:
  struct Source;
  std::unique_ptr<Source> source_;
  std::string name_;
  long line_number_ = 0;
};

// The first bytes of a file (or of stdin, which is then kept in `stdin_bytes` for reading again):
// decompressed when the file is gzip. Used to tell formats apart.
std::string sniff(const std::string& path, std::vector<char>* stdin_bytes,
                  std::size_t bytes = 4096);

}  // namespace filmdem
