#pragma once
// A small OMG IDL reader for the subset Stork's messages use (modules, structs, enums, typedefs,
// primitive types, bounded/unbounded strings, sequences, fixed arrays; annotations and
// preprocessor lines are skipped), and a walker that decodes plain CDR (XCDR1, as Fast CDR 1.x
// writes it) against such a definition into flat columns. Used by `stork-bag export` with the IDL
// text stored in the file's own schema records, so a bag decodes without compiled-in types.

#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace stork::bag {

class IdlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class IdlKind {
  kBool, kChar, kOctet, kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kInt64, kUint64,
  kFloat, kDouble, kString, kEnum, kStruct, kSequence, kUnresolved,
};

struct IdlType {
  IdlKind kind = IdlKind::kUnresolved;
  std::string name;                      ///< struct/enum: fully qualified; unresolved: as written
  std::shared_ptr<IdlType> element;      ///< sequence element
  std::vector<std::uint32_t> dims;       ///< typedef'd array dimensions carried by the type
};

struct IdlField {
  std::string name;
  IdlType type;
  std::vector<std::uint32_t> dims;  ///< fixed array dimensions, outermost first
};

struct IdlStruct {
  std::string name;  ///< fully qualified, e.g. stork::msg::SensorData
  std::vector<IdlField> fields;
};

struct IdlEnum {
  std::string name;
  std::vector<std::string> enumerators;
};

/// Definitions parsed from one or more IDL texts.
class IdlRegistry {
 public:
  /// Parses `text` and adds its definitions. Throws IdlError (with line number) on syntax errors.
  void Parse(const std::string& text);
  const IdlStruct* FindStruct(const std::string& name) const;
  const IdlEnum* FindEnum(const std::string& name) const;
  /// Structs defined, in order of definition.
  const std::vector<std::string>& struct_names() const { return struct_order_; }

  /// Flattened column names of `root`: header.tick, joint_position[0], imu.orientation.w, ...
  /// Throws IdlError if a type is unknown.
  std::vector<std::string> Columns(const std::string& root) const;
  /// Decodes one CDR payload (4-byte encapsulation header first) of type `root` into one text
  /// value per column. Throws IdlError on truncated or malformed data.
  std::vector<std::string> Decode(const std::string& root, const std::uint8_t* data,
                                  std::size_t size) const;

 private:
  friend class IdlParser;
  std::map<std::string, IdlStruct> structs_;
  std::map<std::string, IdlEnum> enums_;
  std::map<std::string, IdlType> typedefs_;
  std::vector<std::string> struct_order_;
};

/// IDL files by name (e.g. "sensor_data.idl" -> text), with their #include lines.
class IdlCatalog {
 public:
  IdlCatalog() = default;
  explicit IdlCatalog(std::vector<std::pair<std::string, std::string>> files);
  /// The IDL files compiled into stork-bag from idl/*.idl at build time.
  static const IdlCatalog& Embedded();

  /// Self-contained IDL text defining `type_name` (e.g. "stork::msg::SensorData"): the file that
  /// defines it with every included file inlined once, in include order, and no #include lines.
  /// Empty if no file defines the type.
  std::string SelfContained(const std::string& type_name) const;

 private:
  std::string Inline(const std::string& file, std::vector<std::string>& done) const;
  std::map<std::string, std::string> files_;
  std::map<std::string, std::string> type_to_file_;
};

}  // namespace stork::bag
