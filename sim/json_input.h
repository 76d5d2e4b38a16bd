// Reading JSON that a user may have edited (or a fuzzer written): the strict pieces every JSON reader of seatwin
// shares (sim/dataset.cpp: manifest.json, calib/nominal.json; sweeps/plan.cpp: plan.json). Internal to the
// readers' .cpp files: it includes nlohmann/json, which the public headers do not.
//
// Why: nlohmann's get<T>() converts a number to any arithmetic T with a static_cast, so `-5` read as an
// unsigned seed, or `1e300` as an int, is undefined behaviour (UBSan reports it; issue 25's fuzz_dataset found the
// first). JsonFits<T> says whether a value converts exactly; JsonGet refuses, with the key, what does not.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "sim/error.h"

namespace seatwin::sim {

namespace json_input_detail {
template <class T, class = void>
struct IsMap : std::false_type {};
template <class T>
struct IsMap<T, std::void_t<typename T::mapped_type>> : std::true_type {};
template <class T, class = void>
struct IsSequence : std::false_type {};
template <class T>
struct IsSequence<T, std::void_t<typename T::value_type,
                                 decltype(std::declval<T>().push_back(std::declval<typename T::value_type>()))>>
    : std::bool_constant<!std::is_same_v<T, std::string>> {};
}  // namespace json_input_detail

// true when nlohmann's get<T>() of `v` is defined and exact in range: an integer T needs a JSON integer within
// T's range (not 2.5, not -5 for an unsigned T), a float needs a number within float's range; arrays and
// objects are checked element by element. Other types (strings) are left to nlohmann's own type_error.
template <class T>
bool JsonFits(const nlohmann::json& v) {
  namespace d = json_input_detail;
  if constexpr (std::is_same_v<T, bool>) {
    return v.is_boolean();
  } else if constexpr (std::is_integral_v<T>) {
    if (v.is_number_unsigned())
      return v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max());
    if (!v.is_number_integer()) return false;
    const std::int64_t x = v.get<std::int64_t>();  // negative here (non-negative integers parse as unsigned)
    return std::is_signed_v<T> && x >= static_cast<std::int64_t>(std::numeric_limits<T>::lowest());
  } else if constexpr (std::is_floating_point_v<T>) {
    return v.is_number() && std::abs(v.get<double>()) <= static_cast<double>(std::numeric_limits<T>::max());
  } else if constexpr (d::IsMap<T>::value) {
    return v.is_object() &&
           std::all_of(v.begin(), v.end(), [](const auto& e) { return JsonFits<typename T::mapped_type>(e); });
  } else if constexpr (d::IsSequence<T>::value) {
    return v.is_array() &&
           std::all_of(v.begin(), v.end(), [](const auto& e) { return JsonFits<typename T::value_type>(e); });
  } else {
    return true;
  }
}

// parses JSON, refusing a key given twice in one object (nlohmann keeps the last one silently) and any syntax
// error, as an InputError of `file`
inline nlohmann::json ParseJsonOnce(const std::string& text, const std::string& file) {
  using nlohmann::json;
  std::vector<std::set<std::string>> keys;  // of each object being parsed
  const json::parser_callback_t no_duplicates = [&](int, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start) {
      keys.emplace_back();
    } else if (event == json::parse_event_t::object_end) {
      keys.pop_back();
    } else if (event == json::parse_event_t::key && !keys.empty()) {
      const std::string key = parsed.get<std::string>();
      if (!keys.back().insert(key).second)
        throw InputError(FileLocation{file}, key, "each key once in an object", "it twice (which one holds?)");
    }
    return true;
  };
  try {
    return json::parse(text, no_duplicates);
  } catch (const json::exception& e) {  // a syntax error, or a number beyond double
    throw InputError(FileLocation{file}, std::string("syntax error in JSON: ") + e.what());
  }
}

// where the keys (or strings) `path` occur in the JSON text, each after the one before: its line and column
// (file only when not found: a locating heuristic for messages, not a parser)
inline FileLocation LocateJson(const std::string& text, std::initializer_list<std::string> path,
                               const std::string& file) {
  std::size_t at = 0;
  for (const std::string& p : path) {
    at = text.find("\"" + p + "\"", at);
    if (at == std::string::npos) return FileLocation{file};
  }
  const std::size_t bol = text.rfind('\n', at);
  const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n');
  const std::size_t col = at - (bol == std::string::npos ? 0 : bol + 1) + 1;
  return FileLocation{file, static_cast<int>(line), static_cast<int>(col)};
}

// j[key] as a T, or an InputError naming `key_path` (default: key): absent, of another type, or a number that
// does not convert exactly (JsonFits)
template <class T>
T JsonGet(const nlohmann::json& j, const char* key, const std::string& file, const std::string& key_path = {}) {
  const std::string path = key_path.empty() ? key : key_path;
  if (!j.is_object() || !j.contains(key))
    throw InputError(FileLocation{file}, path, "the key to be present", "nothing");
  const nlohmann::json& v = j.at(key);
  try {
    if (JsonFits<T>(v)) return v.get<T>();
  } catch (const nlohmann::json::exception&) {
  }
  throw InputError(FileLocation{file}, path, "a value of the right type", v.dump());
}

}  // namespace seatwin::sim
