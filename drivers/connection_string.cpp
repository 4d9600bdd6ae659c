#include "drivers/connection_string.h"

#include <fmt/format.h>

namespace umbra::drivers {

namespace {

Status ParseParams(const std::string& text, const std::string& list, char separator,
                   std::map<std::string, std::string>* params) {
  if (list.empty()) return Status::Ok();
  size_t start = 0;
  while (start <= list.size()) {
    size_t end = list.find(separator, start);
    if (end == std::string::npos) end = list.size();
    const std::string item = list.substr(start, end - start);
    const size_t eq = item.find('=');
    if (item.empty())
      return InvalidArgumentError(fmt::format("connection '{}': empty setting in '{}'", text, list));
    if (eq == std::string::npos)
      return InvalidArgumentError(
          fmt::format("connection '{}': setting '{}' has no value (expected key=value)", text, item));
    const std::string key = item.substr(0, eq);
    if (key.empty())
      return InvalidArgumentError(fmt::format("connection '{}': setting '{}' has no key", text, item));
    if (params->count(key))
      return InvalidArgumentError(fmt::format("connection '{}': setting '{}' given twice", text, key));
    (*params)[key] = item.substr(eq + 1);
    start = end + 1;
  }
  return Status::Ok();
}

}  // namespace

Result<ConnectionString> ParseConnectionString(const std::string& text) {
  ConnectionString c;
  c.text = text;
  if (text.empty()) return InvalidArgumentError("connection string is empty (try 'sim')");
  const size_t split = text.find_first_of(":,");
  c.scheme = text.substr(0, split);
  const std::string rest = split == std::string::npos ? "" : text.substr(split + 1);
  if (c.scheme.empty()) return InvalidArgumentError(fmt::format("connection '{}': missing the scheme", text));
  if (split != std::string::npos && rest.empty())
    return InvalidArgumentError(fmt::format("connection '{}': nothing after '{}'", text, text[split]));
  if (c.scheme == "sim") {
    UMBRA_RETURN_IF_ERROR(ParseParams(text, rest, ',', &c.params));
    return c;
  }
  if (split != std::string::npos && text[split] != ':')
    return InvalidArgumentError(fmt::format("connection '{}': expected ':' after '{}'", text, c.scheme));
  const size_t q = rest.find('?');
  c.target = rest.substr(0, q);
  if (c.target.empty())
    return InvalidArgumentError(fmt::format("connection '{}': missing the {} after '{}:'", text,
                                            c.scheme == "serial" ? "port path" : "device", c.scheme));
  if (q != std::string::npos) {
    if (q + 1 == rest.size())
      return InvalidArgumentError(fmt::format("connection '{}': nothing after '?'", text));
    UMBRA_RETURN_IF_ERROR(ParseParams(text, rest.substr(q + 1), '&', &c.params));
  }
  return c;
}

}  // namespace umbra::drivers
