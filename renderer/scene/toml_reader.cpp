#include "renderer/scene/toml_reader.h"

#include <cmath>
#include <sstream>

#include <fmt/format.h>

namespace facefarm {

std::string describe_toml_value(const toml::node& n) {
  std::ostringstream s;
  if (n.is_string()) {
    s << '"' << n.as_string()->get() << '"';
  } else if (n.is_table()) {
    s << "a table";
  } else if (n.is_array()) {
    s << "an array of " << n.as_array()->size();
  } else if (n.is_boolean()) {
    s << (n.as_boolean()->get() ? "true" : "false");
  } else if (n.is_integer()) {
    s << n.as_integer()->get();
  } else if (n.is_floating_point()) {
    s << n.as_floating_point()->get();
  } else {
    s << "a date/time";
  }
  return s.str();
}

TomlReader::TomlReader(const toml::table& table, std::string prefix, std::string file,
                       std::filesystem::path base_dir)
    : table_(&table), prefix_(std::move(prefix)), file_(std::move(file)),
      base_dir_(std::move(base_dir)) {}

bool TomlReader::has(std::string_view key) const { return table_->contains(key); }

std::string TomlReader::field(std::string_view key) const {
  if (prefix_.empty()) return std::string(key);
  if (key.empty()) return prefix_;
  return prefix_ + "." + std::string(key);
}

SourceLocation TomlReader::location_of(const toml::node* n) const {
  // Values inserted by --set have no source region: name the command line instead.
  if (n == nullptr) return location_of(table_);
  const auto& src = n->source();
  if (src.begin.line == 0) return SourceLocation{"--set", 0, 0};
  return SourceLocation{file_, static_cast<int>(src.begin.line),
                        static_cast<int>(src.begin.column)};
}

SourceLocation TomlReader::location(std::string_view key) const {
  return location_of(table_->get(key));
}

void TomlReader::fail(std::string_view key, const std::string& expected) const {
  throw InputError(location(key), field(key), expected);
}

void TomlReader::fail_at(const toml::node* at, std::string_view key,
                         const std::string& expected) const {
  throw InputError(location_of(at), field(key), expected);
}

const toml::node* TomlReader::get(std::string_view key) {
  read_.insert(std::string(key));
  return table_->get(key);
}

const toml::node* TomlReader::node(std::string_view key) { return get(key); }

double TomlReader::number(std::string_view key, double fallback, double lo, double hi,
                          std::string_view unit) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  const std::string range =
      fmt::format("a number in [{}, {}]{}{}", lo, hi, unit.empty() ? "" : " ", unit);
  double v;
  if (n->is_integer()) {
    v = static_cast<double>(n->as_integer()->get());
  } else if (n->is_floating_point()) {
    v = n->as_floating_point()->get();
  } else {
    fail_at(n, key, "expected " + range + ", got " + describe_toml_value(*n));
  }
  if (!std::isfinite(v) || v < lo || v > hi)
    fail_at(n, key, "expected " + range + ", got " + describe_toml_value(*n));
  return v;
}

std::int64_t TomlReader::integer(std::string_view key, std::int64_t fallback,
                                 std::int64_t lo, std::int64_t hi) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  const std::string range = fmt::format("an integer in [{}, {}]", lo, hi);
  if (!n->is_integer()) fail_at(n, key, "expected " + range + ", got " + describe_toml_value(*n));
  const std::int64_t v = n->as_integer()->get();
  if (v < lo || v > hi) fail_at(n, key, "expected " + range + ", got " + describe_toml_value(*n));
  return v;
}

bool TomlReader::boolean(std::string_view key, bool fallback) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  if (!n->is_boolean())
    fail_at(n, key, "expected true or false, got " + describe_toml_value(*n));
  return n->as_boolean()->get();
}

std::string TomlReader::string(std::string_view key, std::string fallback) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  if (!n->is_string()) fail_at(n, key, "expected a string, got " + describe_toml_value(*n));
  return n->as_string()->get();
}

std::string TomlReader::choice(std::string_view key, std::string fallback,
                               const std::vector<std::string>& choices) {
  const toml::node* n = table_->get(key);
  std::string v = string(key, std::move(fallback));
  for (const auto& c : choices)
    if (c == v) return v;
  std::string list;
  for (std::size_t i = 0; i < choices.size(); ++i)
    list += (i ? (i + 1 == choices.size() ? " or " : ", ") : "") + ("\"" + choices[i] + "\"");
  fail_at(n, key, "expected one of " + list + ", got \"" + v + "\"");
}

Vec3 TomlReader::vec3(std::string_view key, Vec3 fallback) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  const auto* a = n->as_array();
  if (!a || a->size() != 3)
    fail_at(n, key, "expected an array of 3 numbers [x, y, z], got " + describe_toml_value(*n));
  Vec3 v;
  for (int i = 0; i < 3; ++i) {
    const toml::node& e = *a->get(i);
    if (e.is_integer()) v[i] = static_cast<double>(e.as_integer()->get());
    else if (e.is_floating_point()) v[i] = e.as_floating_point()->get();
    else fail_at(n, key, "expected an array of 3 numbers [x, y, z], element " +
                             std::to_string(i + 1) + " is " + describe_toml_value(e));
    if (!std::isfinite(v[i])) fail_at(n, key, "expected finite numbers");
  }
  return v;
}

Rgb TomlReader::colour(std::string_view key, Rgb fallback) {
  const toml::node* n = table_->get(key);
  if (n && (n->is_integer() || n->is_floating_point())) {
    const double g = number(key, 0, 0, 1e9);
    return {g, g, g};
  }
  if (!n) {
    get(key);
    return fallback;
  }
  const auto* a = n->as_array();
  if (!a || a->size() != 3) {
    get(key);
    fail_at(n, key, "expected a colour [r, g, b] of 3 non-negative numbers (linear RGB), got " +
                        describe_toml_value(*n));
  }
  const Vec3 v = vec3(key, {});
  if (v.x < 0 || v.y < 0 || v.z < 0)
    fail_at(n, key, "expected a colour [r, g, b] of 3 non-negative numbers (linear RGB)");
  return {v.x, v.y, v.z};
}

std::filesystem::path TomlReader::path(std::string_view key, std::filesystem::path fallback,
                                       bool must_exist) {
  const toml::node* n = table_->get(key);
  const std::string s = string(key, "");
  if (!n) return fallback;
  if (s.empty()) fail_at(n, key, "expected a non-empty path");
  std::filesystem::path p(s);
  if (p.is_relative()) p = base_dir_ / p;
  if (must_exist && !std::filesystem::is_regular_file(p))
    fail_at(n, key, "expected an existing file, \"" + p.string() + "\" not found");
  return p;
}

std::vector<std::string> TomlReader::string_list(std::string_view key,
                                                 std::vector<std::string> fallback) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  const auto* a = n->as_array();
  if (!a) fail_at(n, key, "expected an array of strings, got " + describe_toml_value(*n));
  std::vector<std::string> out;
  for (const auto& e : *a) {
    if (!e.is_string())
      fail_at(n, key, "expected an array of strings, found " + describe_toml_value(e));
    out.push_back(e.as_string()->get());
  }
  return out;
}

std::optional<TomlReader> TomlReader::table(std::string_view key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (!n->is_table()) fail_at(n, key, "expected a table, got " + describe_toml_value(*n));
  return TomlReader(*n->as_table(), field(key), file_, base_dir_);
}

std::vector<TomlReader> TomlReader::table_array(std::string_view key) {
  const toml::node* n = get(key);
  std::vector<TomlReader> out;
  if (!n) return out;
  const auto* a = n->as_array();
  if (!a) fail_at(n, key, "expected an array of tables ([[" + field(key) + "]]), got " +
                              describe_toml_value(*n));
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node* e = a->get(i);
    if (!e->is_table())
      fail_at(e, key, "expected an array of tables ([[" + field(key) + "]]), element " +
                          std::to_string(i + 1) + " is " + describe_toml_value(*e));
    out.emplace_back(*e->as_table(), field(key) + "[" + std::to_string(i) + "]", file_,
                     base_dir_);
  }
  return out;
}

std::vector<std::string> TomlReader::keys() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : *table_) out.emplace_back(k.str());
  return out;
}

void TomlReader::finish() const {
  for (const auto& [k, v] : *table_) {
    if (!read_.count(std::string(k.str())))
      throw InputError(location_of(&v), field(k.str()),
                       "unknown key (see README \"Scene format\" for the keys of [" +
                           (prefix_.empty() ? std::string("top level") : prefix_) + "])");
  }
}

}  // namespace facefarm
