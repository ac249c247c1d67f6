// Whitespace-separated tokens of a text file with the line each is on, for the readers of
// surface_files.hpp; errors are MeshFileError "PATH:LINE: ...".
#pragma once

#include <charconv>
#include <cmath>
#include <string>
#include <string_view>

#include "io/surface_files.hpp"

namespace capsim::io {

/// The whole file; MeshFileError "PATH: cannot open the mesh file" if it cannot be read.
std::string read_text_file(const std::string& path);

class TextScanner {
 public:
  /// `text` must outlive the scanner; `comment`: a character that starts a comment to the end of
  /// the line ('\0': none).
  TextScanner(std::string_view text, std::string path, char comment = '\0', long first_line = 1)
      : s_(text), path_(std::move(path)), comment_(comment), line_(first_line) {}

  /// The next token, or false at the end of the text.
  bool next(std::string_view& token) {
    skip_space();
    if (p_ >= s_.size()) return false;
    token_line_ = line_;
    const size_t b = p_;
    while (p_ < s_.size() && !is_space(s_[p_]) && s_[p_] != comment_) ++p_;
    token = s_.substr(b, p_ - b);
    return true;
  }
  /// The next token, which must exist (`what` names it in the error).
  std::string_view expect(const std::string& what) {
    std::string_view t;
    if (!next(t)) fail("the file ends where " + what + " was expected");
    return t;
  }
  void expect_word(std::string_view word) {
    const std::string w(word);
    const std::string_view t = expect(w);
    if (t != word) fail("expected " + w + ", found '" + std::string(t) + "'");
  }
  double number(const std::string& what) { return to_number(expect(what), what); }
  long integer(const std::string& what) { return to_integer(expect(what), what); }
  /// Skips the rest of the current line.
  void skip_line() {
    while (p_ < s_.size() && s_[p_] != '\n') ++p_;
  }
  /// The line of the last token.
  long line() const { return token_line_; }
  /// Whether the next token is on the same line as the last one.
  bool more_on_line() {
    skip_blank();
    return p_ < s_.size() && s_[p_] != '\n' && s_[p_] != comment_;
  }

  double to_number(std::string_view t, const std::string& what) const {
    double v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec == std::errc::result_out_of_range) return std::strtod(std::string(t).c_str(), nullptr);  // ±inf, ±0
    if (r.ec != std::errc() || r.ptr != t.data() + t.size())
      fail("expected " + what + " (a number), found '" + std::string(t) + "'");
    return v;
  }
  long to_integer(std::string_view t, const std::string& what) const {
    long v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec != std::errc() || r.ptr != t.data() + t.size())
      fail("expected " + what + " (an integer), found '" + std::string(t) + "'");
    return v;
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw MeshFileError(path_ + ":" + std::to_string(token_line_) + ": " + why);
  }

 private:
  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }
  void skip_blank() {
    while (p_ < s_.size() && s_[p_] != '\n' && is_space(s_[p_])) ++p_;
  }
  void skip_space() {
    for (;;) {
      while (p_ < s_.size() && is_space(s_[p_])) line_ += s_[p_++] == '\n';
      if (p_ < s_.size() && comment_ && s_[p_] == comment_)
        skip_line();
      else
        return;
    }
  }
  std::string_view s_;
  std::string path_;
  char comment_;
  size_t p_ = 0;
  long line_, token_line_ = line_;
};

}  // namespace capsim::io
