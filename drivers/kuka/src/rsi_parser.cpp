#include "cellbench/kuka/rsi_parser.hpp"

#include <charconv>
#include <cstring>
#include <system_error>

namespace cellbench::kuka {

const RsiExtra* RsiState::find_extra(std::string_view element, std::string_view attribute) const {
  for (std::size_t i = 0; i < extra_count; ++i) {
    if (extras[i].element_name() == element && extras[i].attribute_name() == attribute) {
      return &extras[i];
    }
  }
  return nullptr;
}

std::string_view to_string(RsiParseStatus s) {
  switch (s) {
    case RsiParseStatus::kOk:
      return "ok";
    case RsiParseStatus::kEmpty:
      return "empty datagram";
    case RsiParseStatus::kNotRob:
      return "root element is not <Rob>";
    case RsiParseStatus::kSyntax:
      return "not well-formed";
    case RsiParseStatus::kTruncated:
      return "truncated before </Rob>";
    case RsiParseStatus::kBadNumber:
      return "a typed value is not a number";
    case RsiParseStatus::kMissingIpoc:
      return "no <IPOC>";
    case RsiParseStatus::kDuplicateIpoc:
      return "more than one <IPOC>";
  }
  return "unknown";
}

namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }
bool is_name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '.' || c == '-' || c == ':';
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char x = a[i];
    char y = b[i];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

template <std::size_t N>
bool copy_bounded(std::array<char, N>& dst, std::string_view src) {
  const std::size_t n = src.size() < N - 1 ? src.size() : N - 1;
  // An empty view may have a null data(); memcpy from null is undefined even for 0 bytes.
  if (n > 0) std::memcpy(dst.data(), src.data(), n);
  dst[n] = '\0';
  return n == src.size();
}

bool parse_double(std::string_view text, double& out) {
  // Tolerate surrounding whitespace inside the quotes, nothing else.
  while (!text.empty() && is_space(text.front())) text.remove_prefix(1);
  while (!text.empty() && is_space(text.back())) text.remove_suffix(1);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && ptr == text.data() + text.size();
}

template <typename Int>
bool parse_int(std::string_view text, Int& out) {
  while (!text.empty() && is_space(text.front())) text.remove_prefix(1);
  while (!text.empty() && is_space(text.back())) text.remove_suffix(1);
  if (text.empty()) return false;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && ptr == text.data() + text.size();
}

// Index of `attr` in a known element's attribute list, or -1.
int index_of(std::string_view attr, const char* const* names) {
  for (int i = 0; i < 6; ++i) {
    if (attr == names[i]) return i;
  }
  return -1;
}

constexpr const char* kCart[6] = {"X", "Y", "Z", "A", "B", "C"};
constexpr const char* kAxes[6] = {"A1", "A2", "A3", "A4", "A5", "A6"};
constexpr const char* kExt[6] = {"E1", "E2", "E3", "E4", "E5", "E6"};

struct Known {
  const char* name;
  RsiState::Field field;
  const char* const* attrs;
};

std::array<double, 6>* slot_of(RsiState& s, RsiState::Field f) {
  switch (f) {
    case RsiState::kRIst:
      return &s.r_ist;
    case RsiState::kRSol:
      return &s.r_sol;
    case RsiState::kAIPos:
      return &s.ai_pos_deg;
    case RsiState::kASPos:
      return &s.as_pos_deg;
    case RsiState::kEIPos:
      return &s.ei_pos;
    case RsiState::kESPos:
      return &s.es_pos;
    case RsiState::kMACur:
      return &s.ma_cur;
    default:
      return nullptr;
  }
}

constexpr Known kKnown[] = {
    {"RIst", RsiState::kRIst, kCart},   {"RSol", RsiState::kRSol, kCart},
    {"AIPos", RsiState::kAIPos, kAxes}, {"ASPos", RsiState::kASPos, kAxes},
    {"EIPos", RsiState::kEIPos, kExt},  {"ESPos", RsiState::kESPos, kExt},
    {"MACur", RsiState::kMACur, kAxes},
};

class Scanner {
 public:
  explicit Scanner(std::string_view s) : s_(s) {}
  bool eof() const { return pos_ >= s_.size(); }
  char peek() const { return s_[pos_]; }
  void skip_space() {
    while (pos_ < s_.size() && is_space(s_[pos_])) ++pos_;
  }
  bool consume(std::string_view lit) {
    if (s_.substr(pos_, lit.size()) == lit) {
      pos_ += lit.size();
      return true;
    }
    return false;
  }
  std::string_view name() {
    const std::size_t start = pos_;
    while (pos_ < s_.size() && is_name_char(s_[pos_])) ++pos_;
    return s_.substr(start, pos_ - start);
  }
  // Reads up to (not including) `c`; false if `c` never comes.
  bool until(char c, std::string_view& out) {
    const std::size_t end = s_.find(c, pos_);
    if (end == std::string_view::npos) return false;
    out = s_.substr(pos_, end - pos_);
    pos_ = end;
    return true;
  }
  void advance(std::size_t n) { pos_ += n; }
  std::size_t pos() const { return pos_; }

 private:
  std::string_view s_;
  std::size_t pos_ = 0;
};

class Parser {
 public:
  Parser(std::string_view text, RsiState& out) : sc_(text), out_(out) {}

  RsiParseStatus run() {
    sc_.skip_space();
    if (sc_.eof()) return RsiParseStatus::kEmpty;
    if (sc_.consume("<?xml")) {
      std::string_view skipped;
      if (!sc_.until('>', skipped)) return RsiParseStatus::kTruncated;
      if (skipped.empty() || skipped.back() != '?') return RsiParseStatus::kSyntax;
      sc_.advance(1);
      sc_.skip_space();
    }
    if (!sc_.consume("<")) return RsiParseStatus::kSyntax;
    if (sc_.name() != "Rob")
      return sc_.eof() ? RsiParseStatus::kTruncated : RsiParseStatus::kNotRob;
    bool self_closing = false;
    if (auto st = attributes(kRoot, nullptr, self_closing); st != RsiParseStatus::kOk) return st;
    if (!self_closing) {
      if (auto st = children(); st != RsiParseStatus::kOk) return st;
    }
    sc_.skip_space();
    if (!sc_.eof()) return RsiParseStatus::kSyntax;
    if (!out_.has(RsiState::kIpoc)) return RsiParseStatus::kMissingIpoc;
    return RsiParseStatus::kOk;
  }

 private:
  enum Context { kRoot, kKnownElement, kDelayElement, kExtraElement, kIgnored };

  RsiParseStatus children() {
    for (;;) {
      sc_.skip_space();
      if (sc_.eof()) return RsiParseStatus::kTruncated;
      if (sc_.consume("</")) {
        const std::string_view n = sc_.name();
        if (sc_.eof()) return RsiParseStatus::kTruncated;
        if (n != "Rob") return RsiParseStatus::kSyntax;
        sc_.skip_space();
        if (sc_.eof()) return RsiParseStatus::kTruncated;
        if (!sc_.consume(">")) return RsiParseStatus::kSyntax;
        return RsiParseStatus::kOk;
      }
      if (!sc_.consume("<")) return RsiParseStatus::kSyntax;  // text directly inside <Rob>
      if (auto st = element(); st != RsiParseStatus::kOk) return st;
    }
  }

  RsiParseStatus element() {
    const std::string_view n = sc_.name();
    if (sc_.eof()) return RsiParseStatus::kTruncated;
    if (n.empty()) return RsiParseStatus::kSyntax;
    element_ = n;
    known_ = nullptr;
    for (const Known& k : kKnown) {
      if (n == k.name) known_ = &k;
    }
    Context ctx = kExtraElement;
    if (known_ != nullptr) {
      ctx = kKnownElement;
      out_.present |= known_->field;
    } else if (n == "Delay") {
      ctx = kDelayElement;
      out_.present |= RsiState::kDelay;
    }
    bool self_closing = false;
    if (auto st = attributes(ctx, known_, self_closing); st != RsiParseStatus::kOk) return st;
    if (self_closing) return RsiParseStatus::kOk;
    // Text content up to the end tag; no nested elements in RSI datagrams.
    std::string_view text;
    if (!sc_.until('<', text)) return RsiParseStatus::kTruncated;
    if (!sc_.consume("</")) return RsiParseStatus::kSyntax;
    const std::string_view end = sc_.name();
    if (sc_.eof()) return RsiParseStatus::kTruncated;
    if (end != n) return RsiParseStatus::kSyntax;
    sc_.skip_space();
    if (sc_.eof()) return RsiParseStatus::kTruncated;
    if (!sc_.consume(">")) return RsiParseStatus::kSyntax;
    if (n == "IPOC") {
      if (out_.has(RsiState::kIpoc)) return RsiParseStatus::kDuplicateIpoc;
      if (!parse_int(text, out_.ipoc)) return RsiParseStatus::kBadNumber;
      out_.present |= RsiState::kIpoc;
      return RsiParseStatus::kOk;
    }
    bool blank = true;
    for (char c : text) blank = blank && is_space(c);
    if (!blank || ctx == kExtraElement) add_extra(n, {}, text);
    return RsiParseStatus::kOk;
  }

  // Reads attributes up to '>' or '/>'.
  RsiParseStatus attributes(Context ctx, const Known* known, bool& self_closing) {
    for (;;) {
      const std::size_t before = sc_.pos();
      sc_.skip_space();
      if (sc_.eof()) return RsiParseStatus::kTruncated;
      if (sc_.consume("/>")) {
        self_closing = true;
        return RsiParseStatus::kOk;
      }
      if (sc_.consume(">")) return RsiParseStatus::kOk;
      if (sc_.pos() == before) return RsiParseStatus::kSyntax;  // attributes need whitespace
      const std::string_view attr = sc_.name();
      if (sc_.eof()) return RsiParseStatus::kTruncated;
      if (attr.empty()) return RsiParseStatus::kSyntax;
      sc_.skip_space();
      if (sc_.eof()) return RsiParseStatus::kTruncated;
      if (!sc_.consume("=")) return RsiParseStatus::kSyntax;
      sc_.skip_space();
      if (sc_.eof()) return RsiParseStatus::kTruncated;
      const char quote = sc_.peek();
      if (quote != '"' && quote != '\'') return RsiParseStatus::kSyntax;
      sc_.advance(1);
      std::string_view value;
      if (!sc_.until(quote, value)) return RsiParseStatus::kTruncated;
      sc_.advance(1);
      if (value.find('<') != std::string_view::npos) return RsiParseStatus::kSyntax;
      if (auto st = attribute(ctx, known, attr, value); st != RsiParseStatus::kOk) return st;
    }
  }

  RsiParseStatus attribute(Context ctx, const Known* known, std::string_view attr,
                           std::string_view value) {
    switch (ctx) {
      case kRoot:
        if (iequals(attr, "type")) out_.root_type_kuka = value == "KUKA";
        return RsiParseStatus::kOk;
      case kKnownElement: {
        const int i = index_of(attr, known->attrs);
        if (i < 0) {
          add_extra(element_, attr, value);
          return RsiParseStatus::kOk;
        }
        double v = 0.0;
        if (!parse_double(value, v)) return RsiParseStatus::kBadNumber;
        (*slot_of(out_, known->field))[static_cast<std::size_t>(i)] = v;
        return RsiParseStatus::kOk;
      }
      case kDelayElement:
        if (attr == "D") {
          if (!parse_int(value, out_.delay)) return RsiParseStatus::kBadNumber;
        } else {
          add_extra(element_, attr, value);
        }
        return RsiParseStatus::kOk;
      case kExtraElement:
        add_extra(element_, attr, value);
        return RsiParseStatus::kOk;
      case kIgnored:
        return RsiParseStatus::kOk;
    }
    return RsiParseStatus::kOk;
  }

  void add_extra(std::string_view element, std::string_view attr, std::string_view text) {
    if (out_.extra_count >= RsiState::kMaxExtras) {
      out_.extras_overflow = true;
      return;
    }
    RsiExtra& e = out_.extras[out_.extra_count++];
    bool ok = copy_bounded(e.element, element);
    ok = copy_bounded(e.attribute, attr) && ok;
    ok = copy_bounded(e.text, text) && ok;
    e.truncated = !ok;
  }

  Scanner sc_;
  RsiState& out_;
  std::string_view element_;
  const Known* known_ = nullptr;
};

}  // namespace

RsiParseStatus RsiParser::parse(std::string_view datagram, RsiState& out) noexcept {
  const std::int64_t t_host_ns = out.t_host_ns;  // set by the caller before parsing
  out.ipoc = 0;
  out.present = 0;
  out.delay = 0;
  out.r_ist = {};
  out.r_sol = {};
  out.ai_pos_deg = {};
  out.as_pos_deg = {};
  out.ei_pos = {};
  out.es_pos = {};
  out.ma_cur = {};
  out.root_type_kuka = false;
  out.extra_count = 0;
  out.extras_overflow = false;
  out.t_host_ns = t_host_ns;
  Parser p(datagram, out);
  return p.run();
}

}  // namespace cellbench::kuka
