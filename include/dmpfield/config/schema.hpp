// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// The one declaration of a configuration section: each key with the member it fills, its type,
/// unit, range and meaning (in the spirit of Drake's Serialize(Archive*) with DRAKE_NVP). The
/// allowed-key check, the parsing, the defaults (read from a default-constructed Settings), the
/// error messages and the tables of config/README.md (TableDoc, `--print-schema`) all come from it:
/// @code
///   Schema<ArmAvoidanceSettings> s;
///   s.boolean("enabled", &ArmAvoidanceSettings::enabled, "switch the whole-arm avoidance");
///   s.number("gain", &ArmAvoidanceSettings::gain, "1/s", Range::positive(), "velocity damper");
///   s.validate([](const ConfigNode& section, ArmAvoidanceSettings& a) { ... });  // cross-key
///   s.read(config["planner"]["arm_avoidance"], settings);
/// @endcode
/// A key is read only when present (an absent key keeps the value settings already has: the
/// default, or what the caller put there), unless required. Errors are ConfigError in the format of
/// config_node.hpp. Reading allocates; it is meant for start-up, never for a control tick.
#pragma once

#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dmpfield/config/config_node.hpp"
#include "dmpfield/config/schema_doc.hpp"
#include "dmpfield/config/schema_lists.hpp"

namespace dmpfield {

/// The keys of one configuration section read into a settings struct S (default-constructible,
/// its defaults are the documented ones). Built once (a function-local static) and kept for the
/// program's life: sections refer to nested schemas by address. Every call may allocate.
template <class S>
class Schema {
 public:
  /// The value type of the member an accessor F (a member pointer or a function S& -> T&) names.
  template <class F>
  using Value = std::remove_reference_t<std::invoke_result_t<F&, S&>>;

  /// One declared key; the modifiers return it for chaining.
  class Key {
   public:
    /// The key must be given. example: a valid value for the documentation (none for a map).
    Key& required(std::string example = "") {
      required_ = true;
      doc_.absent = "required";
      doc_.value = std::move(example);
      return *this;
    }
    /// Leaving the key out means `meaning` (a default computed elsewhere, "zeros"); example is a
    /// valid value for the documentation. Needed when the default-constructed value is unset.
    Key& absent(std::string meaning, std::string example) {
      doc_.absent = std::move(meaning);
      doc_.value = std::move(example);
      return *this;
    }
    /// Words said after the default value: "`0` (3 tau + 10)".
    Key& note(std::string text) {
      doc_.note = std::move(text);
      return *this;
    }
    /// The key is allowed only when the choice `key` (declared in this schema) is `value`.
    Key& when(std::string key, std::string value) {
      doc_.condition_key = std::move(key);
      doc_.condition_value = std::move(value);
      return *this;
    }
    /// The range column, for a key checked in a validate step.
    Key& range_text(std::string text) {
      doc_.range = std::move(text);
      return *this;
    }
    /// A number's range that depends on keys read before it (declared earlier), with its wording.
    Key& bound(std::function<Range(const S&)> range, std::string text) {
      bound_ = std::move(range);
      doc_.range = std::move(text);
      return *this;
    }
    /// A key given while !ok(settings) is an error "`file`: `key path`: `message`".
    Key& needs(std::function<bool(const S&)> ok, std::string message) {
      needs_ = std::move(ok);
      needs_message_ = std::move(message);
      return *this;
    }
    /// The key's row of the documentation (the default filled in by Schema::doc).
    const KeyDoc& doc() const { return doc_; }

   private:
    friend class Schema;
    KeyDoc doc_;
    bool required_ = false;
    bool always_ = false;  // read even when absent (custom keys: their reader decides)
    Range range_ = Range::any();
    std::function<Range(const S&)> bound_;
    std::function<bool(const S&)> needs_;
    std::string needs_message_;
    std::function<void(const ConfigNode&, S&, ListSizes&, const Range&)> read_;
    std::function<std::string(S&)> text_;          // YAML of the value, "" when unset
    std::function<std::string(const S&)> chosen_;  // a choice: the name of the value
    std::function<std::vector<TableDoc>(const std::string&)> nested_;  // a section's tables
  };

  /// name: the table's name in the documentation ("dmp", "planner.arm_avoidance").
  explicit Schema(std::string name = "") : name_(std::move(name)) {}
  const std::string& name() const { return name_; }  ///< as given to the constructor

  /// A finite number in range.
  template <class F>
  Key& number(const char* name, F f, const char* unit, Range range, const char* meaning) {
    std::function<double&(S&)> get = f;
    Key& key = add(name, "number", unit, meaning);
    key.range_ = range;
    key.doc_.range = schema_detail::range_text(range);
    key.read_ = [get](const ConfigNode& v, S& s, ListSizes&, const Range& r) {
      get(s) = v.as_number(r);
    };
    key.text_ = [get](S& s) { return yaml_number(get(s)); };
    return key;
  }

  /// An integer (no fraction, no exponent) in range.
  template <class F>
  Key& integer(const char* name, F f, const char* unit, Range range, const char* meaning) {
    std::function<int&(S&)> get = f;
    Key& key = add(name, "integer", unit, meaning);
    key.range_ = range;
    key.doc_.range = schema_detail::range_text(range);
    key.read_ = [get](const ConfigNode& v, S& s, ListSizes&, const Range& r) {
      get(s) = v.as_integer(r);
    };
    key.text_ = [get](S& s) { return std::to_string(get(s)); };
    return key;
  }

  /// A list of numbers, each in range (an Eigen vector, std::vector<double> or std::optional).
  template <class F>
  Key& list(const char* name, F f, ListSize size, const char* unit, Range range,
            const char* meaning) {
    using V = Value<F>;
    std::function<V&(S&)> get = f;
    Key& key = add(name, schema_detail::list_type(size), unit, meaning);
    key.range_ = range;
    key.doc_.range = schema_detail::list_range(size, range);
    key.read_ = [get, size](const ConfigNode& v, S& s, ListSizes& sizes, const Range& r) {
      int count = size.count;
      std::string why;
      const std::pair<int, std::string>* known =
          size.name.empty() ? nullptr : sizes.find(size.name);
      if (known) {
        count = known->first;
        why = known->second;
      } else if (size.max > 0 && v.is_sequence() && !v.is_null() &&
                 static_cast<int>(v.elements().size()) > size.max) {
        v.fail("a list of at most " + std::to_string(size.max) + " numbers");
      }
      const Eigen::VectorXd values = v.as_vector(count, why, r);
      if (!size.name.empty() && !known) {
        sizes.set(size.name, static_cast<int>(values.size()), v.path());
      }
      schema_detail::ListValue<V>::assign(get(s), values);
    };
    key.text_ = [get](S& s) { return schema_detail::ListValue<V>::text(get(s)); };
    return key;
  }

  /// A unit quaternion [w, x, y, z], normalised (Eigen::Quaterniond or its std::optional).
  template <class F>
  Key& quaternion(const char* name, F f, const char* meaning) {
    std::function<Value<F>&(S&)> get = f;
    Key& key = add(name, "quaternion", "[w, x, y, z]", meaning);
    key.doc_.range = "unit";
    key.read_ = [get](const ConfigNode& v, S& s, ListSizes&, const Range&) {
      get(s) = v.as_quaternion();
    };
    key.text_ = [get](S& s) { return schema_detail::quaternion_text(get(s)); };
    return key;
  }

  /// One of the names of options, read into the enum member.
  template <class F>
  Key& choice(const char* name, F f, std::vector<std::pair<std::string, Value<F>>> options,
              const char* meaning) {
    using E = Value<F>;
    std::function<E&(S&)> get = f;
    std::string type;
    std::vector<std::string> names;
    for (const auto& option : options) {
      type += (type.empty() ? "`" : " \\| `") + option.first + "`";
      names.push_back(option.first);
    }
    Key& key = add(name, type, "", meaning);
    key.read_ = [get, options, names](const ConfigNode& v, S& s, ListSizes&, const Range&) {
      get(s) = options[static_cast<std::size_t>(v.as_choice_index(names))].second;
    };
    key.chosen_ = [get, options](const S& s) {
      for (const auto& option : options) {
        if (option.second == get(const_cast<S&>(s))) return option.first;
      }
      return std::string();
    };
    key.text_ = [chosen = key.chosen_](S& s) { return chosen(s); };
    return key;
  }

  /// `true` or `false`.
  template <class F>
  Key& boolean(const char* name, F f, const char* meaning) {
    std::function<bool&(S&)> get = f;
    Key& key = add(name, "bool", "", meaning);
    key.read_ = [get](const ConfigNode& v, S& s, ListSizes&, const Range&) {
      get(s) = v.as_boolean();
    };
    key.text_ = [get](S& s) { return std::string(get(s) ? "true" : "false"); };
    return key;
  }

  /// A non-empty string.
  template <class F>
  Key& string(const char* name, F f, const char* meaning) {
    return text_key(name, "string", f, false, meaning);
  }

  /// A file path, resolved against the folder of the configuration file when relative.
  template <class F>
  Key& path(const char* name, F f, const char* meaning) {
    return text_key(name, "file", f, true, meaning);
  }

  /// A nested map read by sub (its keys are the table "`this table`.`name`").
  template <class F>
  Key& section(const char* name, F f, const Schema<Value<F>>& sub, const char* meaning) {
    std::function<Value<F>&(S&)> get = f;
    const Schema<Value<F>>* inner = &sub;  // schemas are built once and live as long as the program
    Key& key = add(name, "map", "", meaning);
    key.doc_.absent = "every key at its default";
    key.read_ = [get, inner](const ConfigNode& v, S& s, ListSizes&, const Range&) {
      inner->read(v, get(s));
    };
    key.nested_ = [inner](const std::string& table) { return inner->tables(table); };
    return key;
  }

  /// A key read by its own function, called whether the key is present or not (an absent key is an
  /// undefined node): for sections that depend on others (rollout needs demo). type: "map", ...
  Key& custom(const char* name, const char* type, std::function<void(const ConfigNode&, S&)> read,
              const char* meaning) {
    Key& key = add(name, type, "", meaning);
    key.always_ = true;
    key.read_ = [read](const ConfigNode& v, S& s, ListSizes&, const Range&) { read(v, s); };
    return key;
  }

  /// Appends the keys of other (shared keys such as an obstacle's field gains).
  void include(const Schema& other) {
    for (const Key& key : other.keys_) keys_.push_back(key);
  }

  /// A check after every key is read: cross-key conditions, library validation (section.checked).
  void validate(std::function<void(const ConfigNode& section, S& settings)> check) {
    checks_.push_back(std::move(check));
  }

  /// A check after the choices other keys depend on are read and before the keys they do not
  /// allow are rejected: to say more than "unknown key" about a key another choice allows (its
  /// value, which choice takes it).
  void before_unknown_keys(
      std::function<void(const ConfigNode& section, const S& settings)> check) {
    prechecks_.push_back(std::move(check));
  }

  /// Reads section into settings: first the choices other keys depend on, then the
  /// before_unknown_keys checks, rejects a key not allowed (and a key given twice), reads the
  /// present and the required keys in declaration order, and runs the validate steps. An undefined
  /// (absent) section reads nothing; a null one reads as an empty map. sizes: the named list sizes
  /// the caller fixes ("D").
  void read(const ConfigNode& section, S& settings, ListSizes sizes = {}) const {
    if (!section.defined()) return;
    for (const Key& key : keys_) {
      if (is_selector(key) && active(key, settings)) read_key(key, section, settings, sizes);
    }
    for (const auto& check : prechecks_) check(section, settings);
    section.reject_unknown_keys(allowed(settings));
    for (const Key& key : keys_) {
      if (!is_selector(key) && active(key, settings)) read_key(key, section, settings, sizes);
    }
    for (const auto& check : checks_) check(section, settings);
  }

  /// The keys allowed with the choices of settings, in declaration order.
  std::vector<std::string> allowed(const S& settings) const {
    std::vector<std::string> names;
    for (const Key& key : keys_) {
      if (!active(key, settings)) continue;
      bool seen = false;
      for (const std::string& name : names) seen = seen || name == key.doc_.name;
      if (!seen) names.push_back(key.doc_.name);
    }
    return names;
  }

  /// The declared keys, in declaration order.
  const std::deque<Key>& keys() const { return keys_; }

  /// The table of this schema's keys, defaults from a default-constructed S.
  TableDoc doc(const std::string& table) const {
    S defaults{};
    TableDoc doc{table, {}};
    for (const Key& key : keys_) {
      KeyDoc row = key.doc_;
      if (row.absent.empty() && key.text_) row.value = key.text_(defaults);
      doc.keys.push_back(row);
    }
    return doc;
  }

  /// doc(table) followed by the tables of the nested sections, named "`table`.`key`" (just
  /// "`key`" when table is "top").
  std::vector<TableDoc> tables(const std::string& table) const {
    std::vector<TableDoc> result = {doc(table)};
    for (const Key& key : keys_) {
      if (!key.nested_) continue;
      const std::string name = table == "top" ? key.doc_.name : table + "." + key.doc_.name;
      for (TableDoc& nested : key.nested_(name)) result.push_back(std::move(nested));
    }
    return result;
  }

 private:
  Key& add(const char* name, std::string type, const char* unit, const char* meaning) {
    keys_.emplace_back();
    Key& key = keys_.back();
    key.doc_.name = name;
    key.doc_.type = std::move(type);
    key.doc_.unit = unit;
    key.doc_.meaning = meaning;
    return key;
  }

  template <class F>
  Key& text_key(const char* name, const char* type, F f, bool resolve, const char* meaning) {
    std::function<std::string&(S&)> get = f;
    Key& key = add(name, type, "", meaning);
    key.read_ = [get, resolve](const ConfigNode& v, S& s, ListSizes&, const Range&) {
      get(s) = resolve ? v.resolve_path(v.as_string()) : v.as_string();
    };
    key.text_ = [get](S& s) { return get(s); };
    return key;
  }

  bool is_selector(const Key& key) const {
    if (!key.chosen_) return false;
    for (const Key& other : keys_) {
      if (other.doc_.condition_key == key.doc_.name) return true;
    }
    return false;
  }

  bool active(const Key& key, const S& settings) const {
    if (key.doc_.condition_key.empty()) return true;
    for (const Key& selector : keys_) {
      if (selector.doc_.name == key.doc_.condition_key && selector.chosen_ &&
          active(selector, settings)) {
        return selector.chosen_(settings) == key.doc_.condition_value;
      }
    }
    return false;
  }

  void read_key(const Key& key, const ConfigNode& section, S& settings, ListSizes& sizes) const {
    if (!section.has(key.doc_.name) && !key.required_ && !key.always_) return;
    const ConfigNode value = section[key.doc_.name];
    if (key.needs_ && value.defined() && !key.needs_(settings)) {
      value.fail_with(key.needs_message_);
    }
    key.read_(value, settings, sizes, key.bound_ ? key.bound_(settings) : key.range_);
  }

  std::string name_;
  std::deque<Key> keys_;  // a deque: the Key& handed out stay valid as keys are added
  std::vector<std::function<void(const ConfigNode&, const S&)>> prechecks_;
  std::vector<std::function<void(const ConfigNode&, S&)>> checks_;
};

}  // namespace dmpfield
