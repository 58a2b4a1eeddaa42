// Reading YAML into configuration structs: a Visitor that walks the parsed
// document alongside the struct's description and records every rejection
// with the position of the offending key.
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "gici/core/config_yaml.hpp"

namespace gici::config::detail {
namespace {

// 1-based position in the source text.
struct Position {
  int line = 1;
  int column = 1;
};

Position position_of(const YAML::Mark& mark) {
  if (mark.is_null() || mark.line < 0 || mark.column < 0)
    return {};
  return {mark.line + 1, mark.column + 1};
}

struct Finding {
  Position at;
  Error error;
};

std::string join_path(std::string_view parent, std::string_view key) {
  if (parent.empty())
    return std::string(key);
  std::string path(parent);
  path += '.';
  path += key;
  return path;
}

// A node as short one-line text for "(got '...')".
std::string render(const YAML::Node& node) {
  constexpr std::size_t kMaxChars = 48;
  std::string text;
  if (node.IsScalar()) {
    text = node.Scalar();
  } else if (!node.IsNull()) {
    YAML::Emitter out;
    out.SetMapFormat(YAML::Flow);
    out.SetSeqFormat(YAML::Flow);
    out << node;
    text = out.c_str();
  }
  const std::size_t newline = text.find_first_of("\r\n");
  if (newline != std::string::npos || text.size() > kMaxChars) {
    text = text.substr(0, std::min(newline, kMaxChars - 3)) + "...";
  }
  return text;
}

char lower(char c) {
  return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
}

// Optimal-string-alignment distance (edits, including swapping two neighbours),
// ignoring case.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i)
    d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j)
    d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) &&
          lower(a[i - 2]) == lower(b[j - 1])) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

// The known key closest to `unknown`, or "" when none is close enough.
std::string_view closest(std::string_view unknown, const std::vector<std::string>& known) {
  const std::size_t limit = std::max<std::size_t>(1, unknown.size() / 3);
  std::string_view best;
  std::size_t best_distance = limit + 1;
  for (const std::string& candidate : known) {
    const std::size_t distance = edit_distance(unknown, candidate);
    if (distance < best_distance && distance < candidate.size()) {
      best = candidate;
      best_distance = distance;
    }
  }
  return best;
}

std::string known_list(const std::vector<std::string>& known) {
  std::string out;
  for (const std::string& key : known) {
    if (!out.empty())
      out += ", ";
    out += key;
  }
  return out.empty() ? std::string("no keys") : out;
}

class Reader final : public Visitor {
 public:
  explicit Reader(std::string_view source_name) : source_(source_name) {}

  void begin_root(const YAML::Node& root);
  Status finish();

 protected:
  void scalar(std::string_view key, Slot& slot, Presence presence) override;
  void begin_section(std::string_view key, Style style) override;
  void end_section() override;

 private:
  struct Entry {
    std::string key;
    YAML::Mark key_mark;
    YAML::Node value;
    bool used = false;
  };
  // One mapping being read (the document or a section).
  struct Frame {
    std::string path;
    Position anchor;    // where a missing required key is reported
    bool skip = false;  // the node was rejected: report nothing inside it
    std::vector<Entry> entries;
    std::vector<std::string> known;  // keys the description asked for
  };

  void fail(Position at, Errc code, std::string_view path, std::string_view expected,
            std::string_view got);
  Frame open_mapping(std::string path, Position anchor, const YAML::Node& node);
  Entry* take(Frame& frame, std::string_view key);
  void close(const Frame& frame);

  std::string source_;
  std::vector<Frame> stack_;
  std::vector<Finding> findings_;
};

void Reader::fail(Position at, Errc code, std::string_view path, std::string_view expected,
                  std::string_view got) {
  findings_.push_back({at, make_error(code, "{}:{}:{}: key '{}': expected {} (got '{}')", source_,
                                      at.line, at.column, path, expected, got)});
}

// Collects the entries of a mapping node, rejecting complex and duplicate keys.
Reader::Frame Reader::open_mapping(std::string path, Position anchor, const YAML::Node& node) {
  Frame frame{std::move(path), anchor, false, {}, {}};
  for (const auto& pair : node) {
    const YAML::Node key = pair.first;
    const Position at = position_of(key.Mark());
    if (!key.IsScalar()) {
      fail(at, Errc::kInvalidArgument, frame.path, "a plain key", render(key));
      continue;
    }
    const auto same = [&key](const Entry& e) { return e.key == key.Scalar(); };
    const auto first = std::find_if(frame.entries.begin(), frame.entries.end(), same);
    if (first != frame.entries.end()) {
      const std::string expected =
          fmt::format("each key once (first at line {})", position_of(first->key_mark).line);
      fail(at, Errc::kInvalidArgument, join_path(frame.path, key.Scalar()), expected, key.Scalar());
      continue;
    }
    frame.entries.push_back({key.Scalar(), key.Mark(), pair.second, false});
  }
  return frame;
}

Reader::Entry* Reader::take(Frame& frame, std::string_view key) {
  frame.known.emplace_back(key);
  for (Entry& entry : frame.entries) {
    if (entry.key == key) {
      entry.used = true;
      return &entry;
    }
  }
  return nullptr;
}

// Reports the keys of a finished mapping that the description never asked for.
void Reader::close(const Frame& frame) {
  if (frame.skip)
    return;
  for (const Entry& entry : frame.entries) {
    if (entry.used)
      continue;
    const std::string_view suggestion = closest(entry.key, frame.known);
    const std::string expected = suggestion.empty()
                                     ? "one of " + known_list(frame.known)
                                     : fmt::format("a known key, did you mean '{}'?", suggestion);
    fail(position_of(entry.key_mark), Errc::kNotFound, join_path(frame.path, entry.key), expected,
         entry.key);
  }
}

void Reader::begin_root(const YAML::Node& root) {
  if (root.IsMap()) {
    stack_.push_back(open_mapping("", Position{}, root));
    return;
  }
  Frame frame{"", Position{}, !root.IsNull(), {}, {}};
  if (frame.skip) {
    const Position at = position_of(root.Mark());
    findings_.push_back({at, make_error(Errc::kInvalidArgument,
                                        "{}:{}:{}: expected a mapping at the top level "
                                        "(got '{}')",
                                        source_, at.line, at.column, render(root))});
  }
  stack_.push_back(std::move(frame));
}

void Reader::scalar(std::string_view key, Slot& slot, Presence presence) {
  Frame& frame = stack_.back();
  if (frame.skip)
    return;
  const Entry* entry = take(frame, key);
  const std::string path = join_path(frame.path, key);
  if (entry == nullptr) {
    if (presence == Presence::kRequired) {
      findings_.push_back({frame.anchor, make_error(Errc::kNotFound,
                                                    "{}:{}:{}: key '{}': expected {} (missing "
                                                    "required key)",
                                                    source_, frame.anchor.line, frame.anchor.column,
                                                    path, slot.expected())});
    }
    return;
  }
  const YAML::Node& value = entry->value;
  const Position at = position_of(entry->key_mark);
  if (!value.IsScalar() && !value.IsNull()) {
    fail(at, Errc::kInvalidArgument, path, slot.expected(), render(value));
    return;
  }
  const Verdict verdict = slot.parse(value.Scalar(), value.IsNull());
  if (verdict != Verdict::kAccepted) {
    const Errc code = verdict == Verdict::kOutOfRange ? Errc::kOutOfRange : Errc::kInvalidArgument;
    fail(at, code, path, slot.expected(), render(value));
  }
}

void Reader::begin_section(std::string_view key, Style /*style*/) {
  Frame& parent = stack_.back();
  std::string path = join_path(parent.path, key);
  if (parent.skip) {
    stack_.push_back(Frame{std::move(path), parent.anchor, true, {}, {}});
    return;
  }
  const Entry* entry = take(parent, key);
  const Position anchor = entry != nullptr ? position_of(entry->key_mark) : parent.anchor;
  if (entry != nullptr && entry->value.IsMap()) {
    stack_.push_back(open_mapping(std::move(path), anchor, entry->value));
    return;
  }
  const bool rejected = entry != nullptr && !entry->value.IsNull();
  if (rejected)
    fail(anchor, Errc::kInvalidArgument, path, "a mapping", render(entry->value));
  stack_.push_back(Frame{std::move(path), anchor, rejected, {}, {}});
}

void Reader::end_section() {
  close(stack_.back());
  stack_.pop_back();
}

Status Reader::finish() {
  while (!stack_.empty())
    end_section();
  if (findings_.empty())
    return Status::success();
  const auto earlier = [](const Finding& a, const Finding& b) {
    return a.at.line != b.at.line ? a.at.line < b.at.line : a.at.column < b.at.column;
  };
  return std::min_element(findings_.begin(), findings_.end(), earlier)->error;
}

Error syntax_error(std::string_view source_name, const YAML::ParserException& e) {
  const Position at = position_of(e.mark);
  return make_error(Errc::kParse, "{}:{}:{}: invalid YAML: {}", source_name, at.line, at.column,
                    e.msg);
}

// Counts documents without building them. Used instead of YAML::LoadAll,
// which in yaml-cpp 0.7 never returns on some malformed input (a leading
// ',': the parser reports an empty document again and again without
// consuming the token; fixed upstream after 0.8). Found by pos_config_fuzz.
class DocumentCounter final : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++count == 2)
      second = mark;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { node(mark); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { node(mark); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string&) override {
    node(mark);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    node(mark);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    node(mark);
  }
  void OnMapEnd() override {}
  int count = 0;
  YAML::Mark second;  // where the second document's first node starts

 private:
  void node(const YAML::Mark& mark) {
    if (count == 2 && !second_node_seen_) {
      second = mark;
      second_node_seen_ = true;
    }
  }
  bool second_node_seen_ = false;
};

// The single document of `yaml_text` (a null node for an empty text).
Result<YAML::Node> parse_document(std::string_view yaml_text, std::string_view source_name) {
  const std::string text(yaml_text);
  {
    // A bounded number of documents is looked at: one is right, more are an error.
    constexpr int kMaxCounted = 64;
    std::istringstream in(text);
    YAML::Parser parser(in);
    DocumentCounter counter;
    while (counter.count <= kMaxCounted && parser.HandleNextDocument(counter)) {
    }
    if (counter.count > 1) {
      const Position at = position_of(counter.second);
      if (counter.count > kMaxCounted) {
        return make_error(Errc::kParse,
                          "{}:{}:{}: expected a single YAML document (got more than {})",
                          source_name, at.line, at.column, kMaxCounted);
      }
      return make_error(Errc::kParse, "{}:{}:{}: expected a single YAML document (got {})",
                        source_name, at.line, at.column, counter.count);
    }
    if (counter.count == 0)
      return YAML::Node();
  }
  return YAML::Load(text);
}

}  // namespace

Status read_yaml(std::string_view yaml_text, std::string_view source_name, const Root& root) {
  try {
    Result<YAML::Node> document = parse_document(yaml_text, source_name);
    if (!document.ok())
      return document.error();
    Reader reader(source_name);
    reader.begin_root(*document);
    root(reader);
    return reader.finish();
  } catch (const YAML::ParserException& e) {
    return syntax_error(source_name, e);
  } catch (const std::exception& e) {
    return make_error(Errc::kInternal, "{}: reading configuration failed: {}", source_name,
                      e.what());
  }
}

Result<std::string> read_text_file(const std::string& path) {
  try {
    std::error_code status;
    if (std::filesystem::is_directory(path, status)) {
      return make_error(Errc::kInvalidArgument, "{}: open failed: is a directory", path);
    }
    errno = 0;
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      const int error = errno != 0 ? errno : EIO;
      const Errc code = error == ENOENT   ? Errc::kNotFound
                        : error == EACCES ? Errc::kPermission
                                          : Errc::kIo;
      return make_error(code, "{}: open failed: {}", path, std::generic_category().message(error));
    }
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad())
      return make_error(Errc::kIo, "{}: read failed", path);
    return std::move(text).str();
  } catch (const std::exception& e) {
    return make_error(Errc::kIo, "{}: read failed: {}", path, e.what());
  }
}

}  // namespace gici::config::detail
