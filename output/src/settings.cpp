// Options tables (settings.h): checking, JSON in and out, Markdown, and option names in messages.
#include "kiln/output/settings.h"

#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

namespace kiln::output {

namespace {

using json = nlohmann::json;

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

std::string number_text(double v) {
  if (v == std::floor(v) && std::abs(v) < 1e15) return std::to_string(static_cast<long long>(v));
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string bounds_text(const Setting& s) {
  const bool has_min = std::isfinite(s.min), has_max = std::isfinite(s.max);
  if (s.positive && !has_max) return "> 0";
  if (s.positive) return "> 0 and <= " + number_text(s.max);
  if (has_min && has_max) return "between " + number_text(s.min) + " and " + number_text(s.max);
  if (has_min) return ">= " + number_text(s.min);
  if (has_max) return "<= " + number_text(s.max);
  return "";
}

std::string choices_text(const Setting& s) {
  std::string out;
  for (std::size_t i = 0; i < s.choices.size(); ++i) {
    if (i > 0) out += i + 1 == s.choices.size() ? " or " : ", ";
    out += s.choices[i];
  }
  return out;
}

// A value as the documentation shows it: what CLI11 would print as the default.
std::string value_text(const Setting::Target& target) {
  return std::visit(Overloaded{
                        [](bool* p) { return std::string(*p ? "on" : "off"); },
                        [](std::string* p) { return *p; },
                        [](std::vector<float>* p) {
                          std::string out;
                          for (std::size_t i = 0; i < p->size(); ++i) {
                            if (i > 0) out += ',';
                            out += number_text((*p)[i]);
                          }
                          return out;
                        },
                        [](std::vector<std::string>* p) {
                          std::string out;
                          for (std::size_t i = 0; i < p->size(); ++i) {
                            if (i > 0) out += ' ';
                            out += (*p)[i];
                          }
                          return out;
                        },
                        [](auto* p) { return number_text(double(*p)); },
                    },
                    target);
}

// Reads `value` into the row's target; the error says what the key must be.
std::optional<std::string> assign(const Setting& s, const json& value, const std::filesystem::path& file) {
  return std::visit(Overloaded{
                        [&](bool* p) -> std::optional<std::string> {
                          if (!value.is_boolean()) return std::string("must be true or false");
                          *p = value.get<bool>();
                          return std::nullopt;
                        },
                        [&](std::string* p) -> std::optional<std::string> {
                          if (!s.word.empty() && value.is_number_integer()) {
                            *p = std::to_string(value.get<long long>());
                            return std::nullopt;
                          }
                          if (!value.is_string())
                            return std::string(s.file ? "must be a file name" : "must be a string");
                          *p = value.get<std::string>();
                          if (s.file && !p->empty() && std::filesystem::path(*p).is_relative())
                            *p = (file.parent_path() / *p).string();
                          return std::nullopt;
                        },
                        [&](std::vector<float>* p) -> std::optional<std::string> {
                          const std::string want = "must be an array of " + std::to_string(s.count) + " numbers";
                          if (!value.is_array() || (s.count > 0 && int(value.size()) != s.count)) return want;
                          std::vector<float> out;
                          for (const auto& v : value) {
                            if (!v.is_number()) return want;
                            out.push_back(v.get<float>());
                          }
                          *p = std::move(out);
                          return std::nullopt;
                        },
                        [&](std::vector<std::string>* p) -> std::optional<std::string> {
                          if (!value.is_array()) return std::string("must be an array of strings");
                          std::vector<std::string> out;
                          for (const auto& v : value) {
                            if (!v.is_string()) return std::string("must be an array of strings");
                            out.push_back(v.get<std::string>());
                          }
                          *p = std::move(out);
                          return std::nullopt;
                        },
                        [&](auto* p) -> std::optional<std::string> {
                          using T = std::remove_reference_t<decltype(*p)>;
                          if (!value.is_number()) return std::string("must be a number");
                          if (std::is_integral_v<T> && !value.is_number_integer())
                            return std::string("must be a whole number");
                          const double v = value.get<double>();
                          if (std::is_integral_v<T> && (v < double(std::numeric_limits<T>::lowest()) ||
                                                        v > double(std::numeric_limits<T>::max())))
                            return check_number(s, v).value_or("is out of range");
                          *p = value.get<T>();
                          return std::nullopt;
                        },
                    },
                    s.target);
}

std::optional<std::string> check_word_or_whole(const Setting& s, const std::string& text) {
  if (text == s.word) return std::nullopt;
  std::size_t used = 0;
  long long v = 0;
  try {
    v = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == text.size() && used > 0 && v >= s.min && v <= s.max) return std::nullopt;
  return "must be " + range_text(s) + " (got \"" + text + "\")";
}

std::string normalized(std::string key) {
  for (char& c : key)
    if (c == '-') c = '_';
  return key;
}

}  // namespace

std::string Setting::key() const { return normalized(name); }

Setting Setting::in(double lo, double hi) const {
  Setting s = *this;
  s.min = lo;
  s.max = hi;
  return s;
}

Setting Setting::above_zero() const {
  Setting s = *this;
  s.positive = true;
  return s;
}

Setting Setting::off_at_zero() const {
  Setting s = *this;
  s.zero_is_off = true;
  return s;
}

Setting Setting::one_of(std::vector<std::string> values) const {
  Setting s = *this;
  s.choices = std::move(values);
  return s;
}

Setting Setting::word_or_whole(std::string w, double lo, double hi) const {
  Setting s = in(lo, hi);
  s.word = std::move(w);
  return s;
}

Setting Setting::numbers(int n, double lo) const {
  Setting s = *this;
  s.count = n;
  s.min = lo;
  return s;
}

Setting Setting::path() const {
  Setting s = *this;
  s.file = true;
  return s;
}

Setting option(std::string name, std::string field, Setting::Target target, std::string help) {
  Setting s;
  s.name = std::move(name);
  s.field = std::move(field);
  s.target = target;
  s.help = std::move(help);
  return s;
}

std::string range_text(const Setting& s) {
  const std::string bounds = bounds_text(s);
  if (!s.word.empty()) return s.word + ", or a whole number " + bounds;
  if (!s.zero_is_off || bounds.empty()) return bounds;
  return "0 (off) or " + bounds;
}

std::optional<std::string> check_number(const Setting& s, double v) {
  const bool in_range = v >= s.min && v <= s.max && (!s.positive || v > 0.0);
  if (std::isfinite(v) && (in_range || (s.zero_is_off && v == 0.0))) return std::nullopt;
  return "must be " + (range_text(s).empty() ? std::string("a finite number") : range_text(s)) + " (got " +
         number_text(v) + ")";
}

std::optional<std::string> check(const Setting& s) {
  return std::visit(Overloaded{
                        [&](bool*) -> std::optional<std::string> { return std::nullopt; },
                        [&](std::vector<std::string>*) -> std::optional<std::string> { return std::nullopt; },
                        [&](std::string* p) -> std::optional<std::string> {
                          if (!s.word.empty()) return check_word_or_whole(s, *p);
                          if (s.choices.empty() || std::find(s.choices.begin(), s.choices.end(), *p) != s.choices.end())
                            return std::nullopt;
                          return "must be " + choices_text(s) + " (got \"" + *p + "\")";
                        },
                        [&](std::vector<float>* p) -> std::optional<std::string> {
                          for (float v : *p)
                            if (auto why = check_number(s, v)) return "each number " + *why;
                          return std::nullopt;
                        },
                        [&](auto* p) { return check_number(s, double(*p)); },
                    },
                    s.target);
}

json to_json(const Settings& settings) {
  json j = json::object();
  for (const Setting& s : settings) {
    if (!s.in_config) continue;
    const auto* text = std::get_if<std::string*>(&s.target);
    if (text && !s.word.empty() && **text != s.word && !check(s))
      j[s.key()] = std::stoll(**text);  // a number that was given as one
    else
      std::visit([&](auto* p) { j[s.key()] = *p; }, s.target);
  }
  return j;
}

Result<void> from_json(const Settings& settings, const json& j, const std::filesystem::path& file,
                       const std::function<bool(const std::string&)>& skip, const UnknownKey& unknown) {
  if (!j.is_object()) return bad_input(file.string(), "not a JSON object");
  for (const auto& [raw_key, value] : j.items()) {
    const std::string key = normalized(raw_key);
    const Setting* row = nullptr;
    for (const Setting& s : settings)
      if (s.in_config && s.key() == key) row = &s;
    if (!row) {
      if (auto r = unknown(key, value); !r) return r;
      continue;
    }
    if (skip(key)) continue;
    auto why = assign(*row, value, file);
    if (!why) why = check(*row);
    if (why) return bad_input(file.string(), "\"" + raw_key + "\" " + *why);
  }
  return {};
}

std::string markdown(const Settings& settings) {
  std::string out = "| option | default | values | meaning |\n|---|---|---|---|\n";
  for (const Setting& s : settings) {
    std::string values = s.choices.empty() ? range_text(s) : choices_text(s);
    if (std::holds_alternative<std::vector<float>*>(s.target) && s.count > 0)
      values = std::to_string(s.count) + " numbers" + (values.empty() ? "" : ", each " + values);
    if (std::holds_alternative<bool*>(s.target)) values = "flag";
    std::string def = value_text(s.target);
    out += "| `--" + s.name + "` | " + (def.empty() ? "" : "`" + def + "`") + " | " + values + " | " + s.help +
           (s.in_config ? "" : " (command line only)") + " |\n";
  }
  return out;
}

std::string with_option_names(std::string message, const Settings& settings) {
  auto word_char = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  auto replace = [&](const std::string& word, const std::string& option) {
    for (std::size_t at = message.find(word); at != std::string::npos; at = message.find(word, at)) {
      const std::size_t end = at + word.size();
      const bool whole = (at == 0 || (!word_char(message[at - 1]) && message[at - 1] != '-')) &&
                         (end == message.size() || !word_char(message[end]));
      if (!whole) {
        at = end;
        continue;
      }
      message.replace(at, word.size(), option);
      at += option.size();
    }
  };
  for (const Setting& s : settings) {
    if (!s.field.empty()) replace(s.field, "--" + s.name);
    if (s.key() != s.field) replace(s.key(), "--" + s.name);
  }
  return message;
}

const Setting* find(const Settings& settings, const std::string& name) {
  for (const Setting& s : settings)
    if (s.name == name) return &s;
  return nullptr;
}

}  // namespace kiln::output
