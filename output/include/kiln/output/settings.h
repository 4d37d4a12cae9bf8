// kiln/output/settings.h — options tables: one row per option, with its name, the field it fills, its
// default, its range and its help.
//
// A table is bound to one settings object (its rows point into it), so the object's member initializers are
// the defaults. The same table drives the command line (CLI11, in cli/main.cpp), bake configs
// (from_json), the manifest's "settings" (to_json) and the option tables of docs/cli.md (markdown).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "kiln/core/result.h"

namespace kiln::output {

struct Setting {
  using Target =
      std::variant<bool*, int*, std::uint32_t*, float*, std::string*, std::vector<float>*, std::vector<std::string>*>;
  std::string name;   // the long option without dashes ("texel-density"); key() is its config/manifest key
  std::string field;  // the library field it fills ("texel_density"), as library errors name it
  std::string help;
  Target target;
  double min = -std::numeric_limits<double>::infinity();  // numbers, and each number of a list
  double max = std::numeric_limits<double>::infinity();
  bool positive = false;             // numbers must be > 0 (beyond min)
  bool zero_is_off = false;          // numbers: 0 is allowed outside [min, max] and turns the option off
  std::vector<std::string> choices;  // strings: the values allowed
  std::string word;                  // strings: a word allowed besides a whole number in [min, max] ("auto")
  int count = 0;                     // lists of numbers: how many
  bool file = false;                 // a file name: relative to the config that gives it
  bool in_config = true;             // false: the command line only (never read from or written to JSON)

  std::string key() const;  // name with '-' as '_'

  // Copies with one more property, for writing tables: option(...).in(0, 64).
  Setting in(double lo, double hi) const;
  Setting above_zero() const;
  Setting off_at_zero() const;
  Setting one_of(std::vector<std::string> values) const;
  Setting word_or_whole(std::string word, double lo, double hi) const;  // a string: "auto" or 0 … 64
  Setting numbers(int n, double lo = -std::numeric_limits<double>::infinity()) const;
  Setting path() const;
};

// A row: `name` as on the command line, the library `field` it fills (empty when none), its target, help.
Setting option(std::string name, std::string field, Setting::Target target, std::string help);
using Settings = std::vector<Setting>;

// Why the value now in the row's target is out of range, or nothing when it is fine.
std::optional<std::string> check(const Setting& setting);
// Why `value` is out of a number row's range ("must be between 0 and 64 (got 70)"), or nothing.
std::optional<std::string> check_number(const Setting& setting, double value);
// The range of a number row in words ("between 0 and 64", "> 0"), empty when it has none.
std::string range_text(const Setting& setting);

// The value of every row (in_config rows), by key.
nlohmann::json to_json(const Settings& settings);

// Sets the rows whose keys `json` holds (either spelling of the name), except those `skip` returns true
// for. Each value is checked for type and range; an error names `file` and the key (ErrorCode::bad_input).
// Keys of no row go to `unknown`, which returns an error, or an empty result when it takes the key.
using UnknownKey = std::function<Result<void>(const std::string& key, const nlohmann::json& value)>;
Result<void> from_json(const Settings& settings, const nlohmann::json& json, const std::filesystem::path& file,
                       const std::function<bool(const std::string& key)>& skip, const UnknownKey& unknown);

// A Markdown table of the rows: option, default, range or values, meaning. `settings` is bound to a
// default-constructed object.
std::string markdown(const Settings& settings);

// The message of a library error with every field name of `settings` replaced by its option ("--name").
std::string with_option_names(std::string message, const Settings& settings);

// The row named `name`, or null.
const Setting* find(const Settings& settings, const std::string& name);

}  // namespace kiln::output
