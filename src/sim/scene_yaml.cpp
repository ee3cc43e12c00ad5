// The scene files' YAML, read without OpenCV (see scene_yaml.hpp).
//
// Two steps: the text becomes logical lines (comments, blank lines, the
// directive and `---` gone; each with its indentation and line number), then
// a recursive descent reads block maps and sequences by indentation and hands
// each inline value (scalar, or flow collection joined over the lines it
// spans) to the flow reader.
#include "sim/scene_yaml.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <vector>

namespace arfluid::sim {

namespace {

struct Line {
  int number;
  int indent;
  std::string content;  // without the indentation, comment and trailing blanks
};

[[noreturn]] void fail(int line, const std::string& what) { throw YamlError("line " + std::to_string(line) + ": " + what); }

bool starts_flow(char c) { return c == '{' || c == '[' || c == '"' || c == '\''; }

// Quotes while a line is read left to right: a quote opens only where a
// scalar may start (at the start, or after a blank, '{', '[' or ',').
struct QuoteScan {
  char quote = 0;
  // Steps over s[k] (and an escaped character after it); true when s[k] is
  // outside quotes and opens none.
  bool outside(const std::string& s, size_t& k) {
    const char c = s[k];
    if (quote != 0) {
      if (c == '\\' && quote == '"') ++k;
      else if (c == quote) quote = 0;
      return false;
    }
    if ((c == '"' || c == '\'') && (k == 0 || std::string_view(" \t{[,").find(s[k - 1]) != std::string_view::npos)) {
      quote = c;
      return false;
    }
    return true;
  }
};

// Cuts a comment: '#' at the start or after a blank, outside quotes.
std::string without_comment(const std::string& s) {
  QuoteScan scan;
  for (size_t k = 0; k < s.size(); ++k) {
    if (scan.outside(s, k) && s[k] == '#' && (k == 0 || s[k - 1] == ' ' || s[k - 1] == '\t')) return s.substr(0, k);
  }
  return s;
}

std::vector<Line> logical_lines(std::string_view text) {
  std::vector<Line> lines;
  int number = 0;
  size_t at = 0;
  while (at < text.size()) {
    size_t end = text.find('\n', at);
    if (end == std::string_view::npos) end = text.size();
    std::string raw(text.substr(at, end - at));
    at = end + 1;
    ++number;
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    for (const char c : raw) {
      const auto u = static_cast<unsigned char>(c);
      if ((u < 0x20 && c != '\t') || u == 0x7f) fail(number, "control character " + std::to_string(u) + ": not a text file");
    }
    if (lines.empty() && raw.starts_with("%")) continue;  // %YAML:1.0
    std::string s = without_comment(raw);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.pop_back();
    if (s.empty()) continue;
    if (s == "---") {
      if (!lines.empty()) fail(number, "a second document (---): a scene file holds one");
      continue;
    }
    if (s == "...") break;
    const size_t indent = s.find_first_not_of(' ');
    if (s[indent] == '\t') fail(number, "a tab in the indentation (indent with spaces)");
    lines.push_back({number, static_cast<int>(indent), s.substr(indent)});
  }
  return lines;
}

// A plain scalar: integer, real, or string.
SceneNode plain_scalar(std::string_view s) {
  SceneNode n;
  if (s.empty()) return n;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  long long whole = 0;
  const char* digits = (*b == '+' || *b == '-') ? b + 1 : b;
  if (digits < e && std::all_of(digits, e, [](char c) { return c >= '0' && c <= '9'; })) {
    const auto [end, ec] = std::from_chars(*b == '+' ? b + 1 : b, e, whole);
    if (ec == std::errc() && end == e && whole >= std::numeric_limits<int>::min() && whole <= std::numeric_limits<int>::max()) {
      n.kind = SceneNode::Kind::integer;
      n.number = static_cast<double>(whole);
      return n;
    }
  }
  // YAML's special reals.
  const std::string_view body = (*b == '+' || *b == '-') ? s.substr(1) : s;
  const double sign = *b == '-' ? -1.0 : 1.0;
  if (body == ".inf" || body == ".Inf" || body == ".INF") {
    n.kind = SceneNode::Kind::real;
    n.number = sign * std::numeric_limits<double>::infinity();
    return n;
  }
  if (s == ".nan" || s == ".NaN" || s == ".NAN") {
    n.kind = SceneNode::Kind::real;
    n.number = std::numeric_limits<double>::quiet_NaN();
    return n;
  }
  // [+-] (digits [. digits?] | . digits) [e [+-] digits]
  size_t k = 0;
  auto run = [&](std::string_view t, size_t from) {
    size_t to = from;
    while (to < t.size() && t[to] >= '0' && t[to] <= '9') ++to;
    return to - from;
  };
  const size_t int_digits = run(body, k);
  k += int_digits;
  size_t frac_digits = 0;
  if (k < body.size() && body[k] == '.') {
    ++k;
    frac_digits = run(body, k);
    k += frac_digits;
  }
  bool number_like = int_digits + frac_digits > 0;
  if (number_like && k < body.size() && (body[k] == 'e' || body[k] == 'E')) {
    ++k;
    if (k < body.size() && (body[k] == '+' || body[k] == '-')) ++k;
    const size_t exp_digits = run(body, k);
    number_like = exp_digits > 0;
    k += exp_digits;
  }
  if (number_like && k == body.size()) {
    n.kind = SceneNode::Kind::real;
    n.number = std::strtod(std::string(s).c_str(), nullptr);
    return n;
  }
  n.kind = SceneNode::Kind::string;
  n.text = std::string(s);
  return n;
}

// Reads one inline value: a flow map or sequence (over the text of the lines
// it spans, joined by '\n'), a quoted string, or a plain scalar.
class FlowReader {
 public:
  FlowReader(std::string text, std::vector<std::pair<size_t, int>> line_starts)
      : text_(std::move(text)), line_starts_(std::move(line_starts)) {}

  // The whole text as one value (block context: a plain scalar runs to the end).
  SceneNode whole() {
    skip_blanks();
    SceneNode v = at_end() || !starts_flow(peek()) ? block_plain() : value();
    skip_blanks();
    if (!at_end()) fail(line(), "unexpected '" + std::string(1, peek()) + "' after the value");
    return v;
  }

 private:
  std::string text_;
  std::vector<std::pair<size_t, int>> line_starts_;  // offset in text_ -> line number
  size_t pos_ = 0;

  bool at_end() const { return pos_ >= text_.size(); }
  char peek() const { return text_[pos_]; }
  int line() const {
    int n = line_starts_.front().second;
    for (const auto& [offset, number] : line_starts_)
      if (offset <= pos_) n = number;
    return n;
  }
  void skip_blanks() {
    while (!at_end() && (peek() == ' ' || peek() == '\t' || peek() == '\n')) ++pos_;
  }

  SceneNode block_plain() {
    SceneNode v = plain_scalar(std::string_view(text_).substr(pos_));
    pos_ = text_.size();
    return v;
  }

  SceneNode value() {
    skip_blanks();
    if (at_end()) return {};
    const char c = peek();
    if (c == '{' || c == '[') return flow_collection();
    if (c == '"' || c == '\'') {
      SceneNode v;
      v.kind = SceneNode::Kind::string;
      v.text = quoted();
      return v;
    }
    // A plain scalar inside a flow collection ends at ',', ']', '}' or the line's end.
    const size_t from = pos_;
    while (!at_end() && peek() != ',' && peek() != ']' && peek() != '}' && peek() != '\n') ++pos_;
    std::string_view s = std::string_view(text_).substr(from, pos_ - from);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
    return plain_scalar(s);
  }

  std::string quoted() {
    const char q = peek();
    const int start_line = line();
    ++pos_;
    std::string s;
    while (true) {
      if (at_end()) fail(start_line, std::string("a ") + q + " that is never closed");
      const char c = text_[pos_++];
      if (c == q) {
        if (q == '\'' && !at_end() && peek() == '\'') {  // '' inside single quotes
          s += '\'';
          ++pos_;
          continue;
        }
        return s;
      }
      if (c == '\\' && q == '"' && !at_end()) {
        const char e = text_[pos_++];
        s += e == 'n' ? '\n' : e == 't' ? '\t' : e;
        continue;
      }
      s += c;
    }
  }

  std::string flow_key() {
    skip_blanks();
    if (!at_end() && (peek() == '"' || peek() == '\'')) return quoted();
    const size_t from = pos_;
    while (!at_end() && peek() != ':' && peek() != ',' && peek() != '}' && peek() != '\n') ++pos_;
    std::string k = text_.substr(from, pos_ - from);
    while (!k.empty() && (k.back() == ' ' || k.back() == '\t')) k.pop_back();
    if (k.empty()) fail(line(), "a key is missing before ':'");
    return k;
  }

  // A { } map or a [ ] sequence: elements separated by ',' up to the closing bracket.
  SceneNode flow_collection() {
    const char open = peek(), close = open == '{' ? '}' : ']';
    const int start_line = line();
    ++pos_;
    SceneNode c;
    c.kind = open == '{' ? SceneNode::Kind::map : SceneNode::Kind::seq;
    skip_blanks();
    if (!at_end() && peek() == close) {
      ++pos_;
      return c;
    }
    while (true) {
      if (open == '{') {
        std::string key = flow_key();
        skip_blanks();
        if (at_end() || peek() != ':') fail(line(), "expected ':' after the key '" + key + "'");
        ++pos_;
        c.entries.emplace_back(std::move(key), value());
      } else {
        c.items.push_back(value());
      }
      skip_blanks();
      if (at_end()) fail(start_line, std::string("a '") + open + "' that is never closed");
      if (peek() == close) {
        ++pos_;
        return c;
      }
      if (peek() != ',')
        fail(line(), std::string("expected ',' or '") + close + "' in the " + open + " " + close + " opened on line " +
                         std::to_string(start_line) + ", found '" + peek() + "'");
      ++pos_;
    }
  }
};

// Where `key: value` has its ':' (followed by a blank or the end), or npos
// when the content is no key (it starts like a value, or has no such ':').
size_t key_colon(const std::string& s) {
  if (s.empty() || starts_flow(s[0])) return std::string::npos;
  for (size_t k = 0; k < s.size(); ++k) {
    if (s[k] == '{' || s[k] == '[' || s[k] == ',') return std::string::npos;
    if (s[k] == ':' && (k + 1 == s.size() || s[k + 1] == ' ')) return k == 0 ? std::string::npos : k;
  }
  return std::string::npos;
}

class BlockReader {
 public:
  explicit BlockReader(std::vector<Line> lines) : lines_(std::move(lines)) {}

  SceneNode document() {
    if (lines_.empty()) return {};
    SceneNode root = block(lines_[0].indent);
    if (i_ < lines_.size()) fail(lines_[i_].number, "unexpected indentation");
    return root;
  }

 private:
  std::vector<Line> lines_;
  size_t i_ = 0;

  static bool is_item(const std::string& s) { return s == "-" || s.starts_with("- "); }

  SceneNode block(int indent) { return is_item(lines_[i_].content) ? block_seq(indent) : block_map(indent); }

  // The value after "key:" or "-" on its own: the deeper block below, if any.
  SceneNode nested(int indent, bool seq_may_share_indent) {
    if (i_ >= lines_.size()) return {};
    const Line& next = lines_[i_];
    if (next.indent > indent || (seq_may_share_indent && next.indent == indent && is_item(next.content)))
      return block(next.indent);
    return {};
  }

  // An inline value starting at `text` on the current line; a flow collection
  // left open takes the following lines until it closes.
  SceneNode inline_value(std::string text, int number) {
    std::vector<std::pair<size_t, int>> starts{{0, number}};
    int depth = 0;
    QuoteScan scan;
    auto balance = [&](const std::string& s) {
      for (size_t k = 0; k < s.size(); ++k) {
        if (!scan.outside(s, k)) continue;
        if (s[k] == '{' || s[k] == '[') ++depth;
        if (s[k] == '}' || s[k] == ']') --depth;
      }
    };
    if (!text.empty() && (text[0] == '{' || text[0] == '[')) {
      balance(text);
      while (depth > 0 && i_ < lines_.size()) {
        starts.emplace_back(text.size() + 1, lines_[i_].number);
        text += '\n' + lines_[i_].content;
        balance(lines_[i_].content);
        ++i_;
      }
    }
    return FlowReader(std::move(text), std::move(starts)).whole();
  }

  SceneNode block_map(int indent) {
    SceneNode m;
    m.kind = SceneNode::Kind::map;
    while (i_ < lines_.size() && lines_[i_].indent == indent) {
      const Line line = lines_[i_];
      if (is_item(line.content)) fail(line.number, "a sequence item '-' among the keys of a map");
      const size_t colon = key_colon(line.content);
      if (colon == std::string::npos) fail(line.number, "expected 'key: value'");
      std::string key = line.content.substr(0, colon);
      while (!key.empty() && key.back() == ' ') key.pop_back();
      std::string rest = line.content.substr(colon + 1);
      rest.erase(0, rest.find_first_not_of(' ') == std::string::npos ? rest.size() : rest.find_first_not_of(' '));
      ++i_;
      m.entries.emplace_back(std::move(key), rest.empty() ? nested(indent, true) : inline_value(rest, line.number));
    }
    if (i_ < lines_.size() && lines_[i_].indent > indent) fail(lines_[i_].number, "unexpected indentation");
    return m;
  }

  SceneNode block_seq(int indent) {
    SceneNode s;
    s.kind = SceneNode::Kind::seq;
    while (i_ < lines_.size() && lines_[i_].indent == indent && is_item(lines_[i_].content)) {
      Line& line = lines_[i_];
      const size_t from = line.content.find_first_not_of(' ', 1);
      if (from == std::string::npos) {  // "-" alone: the item is the block below
        ++i_;
        s.items.push_back(nested(indent, false));
        continue;
      }
      std::string rest = line.content.substr(from);
      if (key_colon(rest) != std::string::npos) {
        // "- key: value": a map whose keys line up with this first one.
        line.indent = indent + static_cast<int>(from);
        line.content = rest;
        s.items.push_back(block_map(line.indent));
        continue;
      }
      const int number = line.number;
      ++i_;
      s.items.push_back(inline_value(rest, number));
    }
    if (i_ < lines_.size() && lines_[i_].indent > indent) fail(lines_[i_].number, "unexpected indentation");
    return s;
  }
};

}  // namespace

SceneNode parse_scene_yaml(std::string_view text) { return BlockReader(logical_lines(text)).document(); }

}  // namespace arfluid::sim
