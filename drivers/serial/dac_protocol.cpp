#include "drivers/serial/dac_protocol.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <sstream>
#include <vector>

namespace umbra::drivers::dac {

namespace {

std::vector<std::string> Split(std::string_view text) {
  std::vector<std::string> words;
  std::istringstream in{std::string(text)};
  std::string w;
  while (in >> w) words.push_back(w);
  return words;
}

bool ToDouble(const std::string& s, double* v) {
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, *v);
  return ec == std::errc() && p == end && std::isfinite(*v);
}

bool ToInt(const std::string& s, int* v) {
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, *v);
  return ec == std::errc() && p == end;
}

Status Garbage(std::string_view line, const std::string& why) {
  return FormatError(fmt::format("reply '{}': {}", line, why));
}

std::string Angle(double deg) { return fmt::format("{:.6f}", deg); }

}  // namespace

const char* OpName(Op op) {
  switch (op) {
    case Op::kId:
      return "ID?";
    case Op::kLimits:
      return "LIM?";
    case Op::kMove:
      return "MOVE";
    case Op::kPosition:
      return "POS?";
    case Op::kSettled:
      return "SETTLED?";
    case Op::kPark:
      return "PARK";
    case Op::kMark:
      return "MARK";
  }
  return "?";
}

unsigned char Checksum(std::string_view text) {
  unsigned char x = 0;
  for (char c : text) x ^= static_cast<unsigned char>(c);
  return x;
}

std::string Frame(const std::string& line, bool checksum) {
  if (!checksum) return line + "\n";
  return fmt::format("{}*{:02X}\n", line, Checksum(line));
}

Result<std::string> Unframe(std::string_view line, bool* had_checksum) {
  const size_t star = line.rfind('*');
  *had_checksum = star != std::string_view::npos;
  if (!*had_checksum) return std::string(line);
  const std::string_view body = line.substr(0, star);
  const std::string_view hex = line.substr(star + 1);
  unsigned value = 0;
  auto [p, ec] = std::from_chars(hex.data(), hex.data() + hex.size(), value, 16);
  if (hex.size() != 2 || ec != std::errc() || p != hex.data() + hex.size())
    return FormatError(fmt::format("line '{}': malformed checksum '*{}'", line, hex));
  if (value != Checksum(body))
    return FormatError(
        fmt::format("line '{}': checksum *{} does not match *{:02X}", line, hex, Checksum(body)));
  return std::string(body);
}

std::string EncodeCommand(const Command& c, bool checksum) {
  switch (c.op) {
    case Op::kMove:
      return Frame(fmt::format("MOVE {} {}", Angle(c.target.x_deg), Angle(c.target.y_deg)), checksum);
    case Op::kMark:
      return Frame(fmt::format("MARK {}", c.channel), checksum);
    default:
      return Frame(OpName(c.op), checksum);
  }
}

Result<Reply> ParseReply(std::string_view raw, Op command, bool require_checksum) {
  bool had = false;
  UMBRA_ASSIGN_OR_RETURN(std::string line, Unframe(raw, &had));
  if (require_checksum && !had) return Garbage(raw, "missing the *HH checksum");
  const std::vector<std::string> w = Split(line);
  if (w.empty()) return Garbage(raw, "empty reply");
  Reply r;
  if (w[0] == "ERR") {
    r.kind = Reply::Kind::kError;
    if (w.size() < 2 || !ToInt(w[1], &r.error_code)) return Garbage(raw, "ERR without a numeric code");
    const size_t msg = line.find(w[1], 3) + w[1].size();
    r.error_message = msg < line.size() ? line.substr(line.find_first_not_of(' ', msg)) : "";
    return r;
  }
  auto expect = [&](const char* word, size_t n) -> Status {
    if (w[0] != word || w.size() != n)
      return Garbage(
          raw, fmt::format("expected '{}' with {} value(s) in answer to {}", word, n - 1, OpName(command)));
    return Status::Ok();
  };
  switch (command) {
    case Op::kMove:
    case Op::kPark:
    case Op::kMark:
      UMBRA_RETURN_IF_ERROR(expect("OK", 1));
      r.kind = Reply::Kind::kOk;
      return r;
    case Op::kId:
      if (w[0] != "ID" || w.size() < 2) return Garbage(raw, "expected 'ID <text>' in answer to ID?");
      r.kind = Reply::Kind::kId;
      r.id = line.substr(line.find_first_not_of(' ', 2));
      return r;
    case Op::kLimits: {
      UMBRA_RETURN_IF_ERROR(expect("LIM", 5));
      GalvoLimits& l = r.limits;
      if (!ToDouble(w[1], &l.x_min_deg) || !ToDouble(w[2], &l.x_max_deg) || !ToDouble(w[3], &l.y_min_deg) ||
          !ToDouble(w[4], &l.y_max_deg))
        return Garbage(raw, "LIM values are not numbers");
      if (!(l.x_min_deg < l.x_max_deg && l.y_min_deg < l.y_max_deg))
        return Garbage(raw, "LIM ranges are empty");
      r.kind = Reply::Kind::kLimits;
      return r;
    }
    case Op::kPosition:
      UMBRA_RETURN_IF_ERROR(expect("POS", 3));
      if (!ToDouble(w[1], &r.position.x_deg) || !ToDouble(w[2], &r.position.y_deg))
        return Garbage(raw, "POS values are not numbers");
      r.kind = Reply::Kind::kPosition;
      return r;
    case Op::kSettled:
      UMBRA_RETURN_IF_ERROR(expect("SETTLED", 2));
      if (w[1] != "0" && w[1] != "1") return Garbage(raw, "SETTLED must be 0 or 1");
      r.kind = Reply::Kind::kSettled;
      r.settled = w[1] == "1";
      return r;
  }
  return Garbage(raw, "unexpected reply");
}

Result<Command> ParseCommand(std::string_view line) {
  const std::vector<std::string> w = Split(line);
  auto bad = [&](const std::string& why) {
    return InvalidArgumentError(fmt::format("command '{}': {}", line, why));
  };
  if (w.empty()) return bad("empty");
  Command c;
  const std::string& op = w[0];
  auto no_args = [&](Op o) -> Result<Command> {
    if (w.size() != 1) return bad("takes no arguments");
    c.op = o;
    return c;
  };
  if (op == "ID?") return no_args(Op::kId);
  if (op == "LIM?") return no_args(Op::kLimits);
  if (op == "POS?") return no_args(Op::kPosition);
  if (op == "SETTLED?") return no_args(Op::kSettled);
  if (op == "PARK") return no_args(Op::kPark);
  if (op == "MOVE") {
    if (w.size() != 3 || !ToDouble(w[1], &c.target.x_deg) || !ToDouble(w[2], &c.target.y_deg))
      return bad("expected MOVE <x_deg> <y_deg>");
    c.op = Op::kMove;
    return c;
  }
  if (op == "MARK") {
    if (w.size() != 2 || !ToInt(w[1], &c.channel) || c.channel < 1 || c.channel > 4)
      return bad("expected MARK <1..4>");
    c.op = Op::kMark;
    return c;
  }
  return NotFoundError(fmt::format("command '{}': unknown", line));
}

std::string EncodeReply(const Reply& r, bool checksum) {
  switch (r.kind) {
    case Reply::Kind::kOk:
      return Frame("OK", checksum);
    case Reply::Kind::kId:
      return Frame("ID " + r.id, checksum);
    case Reply::Kind::kLimits:
      return Frame(fmt::format("LIM {} {} {} {}", Angle(r.limits.x_min_deg), Angle(r.limits.x_max_deg),
                               Angle(r.limits.y_min_deg), Angle(r.limits.y_max_deg)),
                   checksum);
    case Reply::Kind::kPosition:
      return Frame(fmt::format("POS {} {}", Angle(r.position.x_deg), Angle(r.position.y_deg)), checksum);
    case Reply::Kind::kSettled:
      return Frame(r.settled ? "SETTLED 1" : "SETTLED 0", checksum);
    case Reply::Kind::kError:
      return Frame(fmt::format("ERR {} {}", r.error_code, r.error_message), checksum);
  }
  return Frame("ERR 5 internal", checksum);
}

}  // namespace umbra::drivers::dac
