#include "idl.h"

#include <cctype>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <functional>
#include <sstream>

namespace stork::bag {

// ---- tokenizer and parser -----------------------------------------------------------------------

struct IdlToken {
  std::string text;
  int line = 0;
};

namespace {

std::vector<IdlToken> Tokenize(const std::string& s) {
  std::vector<IdlToken> out;
  int line = 1;
  std::size_t i = 0;
  const std::size_t n = s.size();
  bool line_start = true;
  while (i < n) {
    const char c = s[i];
    if (c == '\n') {
      ++line;
      ++i;
      line_start = true;
      continue;
    }
    if (std::isspace(static_cast<unsigned char>(c)) != 0) {
      ++i;
      continue;
    }
    if (line_start && c == '#') {  // preprocessor line
      while (i < n && s[i] != '\n') ++i;
      continue;
    }
    line_start = false;
    if (c == '/' && i + 1 < n && s[i + 1] == '/') {
      while (i < n && s[i] != '\n') ++i;
      continue;
    }
    if (c == '/' && i + 1 < n && s[i + 1] == '*') {
      i += 2;
      while (i + 1 < n && !(s[i] == '*' && s[i + 1] == '/')) {
        if (s[i] == '\n') ++line;
        ++i;
      }
      if (i + 1 >= n) throw IdlError("IDL line " + std::to_string(line) + ": unterminated comment");
      i += 2;
      continue;
    }
    if (std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_') {
      std::size_t j = i;
      while (j < n && (std::isalnum(static_cast<unsigned char>(s[j])) != 0 || s[j] == '_')) ++j;
      out.push_back({s.substr(i, j - i), line});
      i = j;
      continue;
    }
    if (c == ':' && i + 1 < n && s[i + 1] == ':') {
      out.push_back({"::", line});
      i += 2;
      continue;
    }
    if (c == '"') {  // string literal (annotation arguments)
      std::size_t j = i + 1;
      while (j < n && s[j] != '"') ++j;
      out.push_back({s.substr(i, j + 1 - i), line});
      i = j + 1;
      continue;
    }
    out.push_back({std::string(1, c), line});
    ++i;
  }
  return out;
}

}  // namespace

class IdlParser {
 public:
  IdlParser(IdlRegistry& reg, std::vector<IdlToken> tokens) : reg_(reg), t_(std::move(tokens)) {}

  void Run() {
    while (!AtEnd()) Definition();
  }

 private:
  bool AtEnd() const { return i_ >= t_.size(); }
  const std::string& Peek(std::size_t k = 0) const {
    static const std::string kEmpty;
    return i_ + k < t_.size() ? t_[i_ + k].text : kEmpty;
  }
  [[noreturn]] void Fail(const std::string& why) const {
    const int line = AtEnd() ? (t_.empty() ? 0 : t_.back().line) : t_[i_].line;
    throw IdlError("IDL line " + std::to_string(line) + ": " + why);
  }
  std::string Next() {
    if (AtEnd()) Fail("unexpected end of text");
    return t_[i_++].text;
  }
  void Expect(const std::string& s) {
    if (Peek() != s) Fail("expected '" + s + "', found '" + Peek() + "'");
    ++i_;
  }
  bool Accept(const std::string& s) {
    if (Peek() != s) return false;
    ++i_;
    return true;
  }
  std::string Identifier() {
    const std::string s = Next();
    if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) != 0 || s[0] == '_')) {
      Fail("expected a name, found '" + s + "'");
    }
    return s;
  }
  std::uint32_t Number() {
    const std::string s = Next();
    char* end = nullptr;
    const unsigned long v = std::strtoul(s.c_str(), &end, 0);
    if (end == s.c_str() || *end != '\0') Fail("expected a number, found '" + s + "'");
    return static_cast<std::uint32_t>(v);
  }
  void SkipAnnotations() {
    while (Peek() == "@") {
      ++i_;
      Identifier();
      if (Peek() == "(") {
        int depth = 0;
        do {
          const std::string s = Next();
          if (s == "(") ++depth;
          if (s == ")") --depth;
        } while (depth > 0);
      }
    }
  }
  std::string Scoped(const std::string& name) const {
    std::string s;
    for (const auto& m : scope_) s += m + "::";
    return s + name;
  }
  /// Resolves a name as written against the current scope, innermost first.
  IdlType Resolve(const std::string& written) const {
    std::string name = written;
    const bool absolute = name.rfind("::", 0) == 0;
    if (absolute) name = name.substr(2);
    for (std::size_t depth = absolute ? 0 : scope_.size() + 1; depth-- > 0;) {
      std::string candidate;
      for (std::size_t k = 0; k < depth; ++k) candidate += scope_[k] + "::";
      candidate += name;
      if (reg_.structs_.count(candidate) != 0) return IdlType{IdlKind::kStruct, candidate, nullptr, {}};
      if (reg_.enums_.count(candidate) != 0) return IdlType{IdlKind::kEnum, candidate, nullptr, {}};
      if (auto it = reg_.typedefs_.find(candidate); it != reg_.typedefs_.end()) return it->second;
      if (absolute) break;
    }
    return IdlType{IdlKind::kUnresolved, written, nullptr, {}};
  }

  IdlType Type() {
    SkipAnnotations();
    const std::string w = Next();
    auto prim = [](IdlKind k) { return IdlType{k, "", nullptr, {}}; };
    if (w == "unsigned") {
      const std::string w2 = Next();
      if (w2 == "short") return prim(IdlKind::kUint16);
      if (w2 == "long") {
        if (Accept("long")) return prim(IdlKind::kUint64);
        return prim(IdlKind::kUint32);
      }
      Fail("unsupported type 'unsigned " + w2 + "'");
    }
    if (w == "long") {
      if (Accept("long")) return prim(IdlKind::kInt64);
      if (Peek() == "double") Fail("long double is not supported");
      return prim(IdlKind::kInt32);
    }
    static const std::map<std::string, IdlKind> kPrims = {
        {"boolean", IdlKind::kBool},   {"char", IdlKind::kChar},       {"octet", IdlKind::kOctet},
        {"int8", IdlKind::kInt8},      {"uint8", IdlKind::kUint8},     {"short", IdlKind::kInt16},
        {"int16", IdlKind::kInt16},    {"uint16", IdlKind::kUint16},   {"int32", IdlKind::kInt32},
        {"uint32", IdlKind::kUint32},  {"int64", IdlKind::kInt64},     {"uint64", IdlKind::kUint64},
        {"float", IdlKind::kFloat},    {"double", IdlKind::kDouble},   {"wchar", IdlKind::kUnresolved},
    };
    if (auto it = kPrims.find(w); it != kPrims.end()) {
      if (it->second == IdlKind::kUnresolved) Fail("wide characters are not supported");
      return prim(it->second);
    }
    if (w == "string") {
      if (Accept("<")) {
        Number();
        Expect(">");
      }
      return prim(IdlKind::kString);
    }
    if (w == "wstring") Fail("wstring is not supported");
    if (w == "sequence") {
      Expect("<");
      IdlType seq{IdlKind::kSequence, "", std::make_shared<IdlType>(Type()), {}};
      if (Accept(",")) Number();
      Expect(">");
      return seq;
    }
    std::string name = w;
    if (name == "::") name = "::" + Identifier();
    while (Peek() == "::") {
      ++i_;
      name += "::" + Identifier();
    }
    return Resolve(name);
  }

  std::vector<std::uint32_t> Dims() {
    std::vector<std::uint32_t> dims;
    while (Accept("[")) {
      dims.push_back(Number());
      Expect("]");
    }
    return dims;
  }

  void Definition() {
    SkipAnnotations();
    const std::string w = Next();
    if (w == ";") return;
    if (w == "module") {
      scope_.push_back(Identifier());
      Expect("{");
      while (!Accept("}")) {
        if (AtEnd()) Fail("module not closed");
        Definition();
      }
      scope_.pop_back();
      Accept(";");
      return;
    }
    if (w == "struct") {
      const std::string name = Scoped(Identifier());
      if (Accept(";")) return;  // forward declaration
      IdlStruct def;
      def.name = name;
      if (Accept(":")) {  // inheritance: base fields first
        const IdlType base = Type();
        if (base.kind != IdlKind::kStruct) Fail("unknown base struct");
        def.fields = reg_.structs_.at(base.name).fields;
      }
      Expect("{");
      while (!Accept("}")) {
        if (AtEnd()) Fail("struct " + name + " not closed");
        const IdlType type = Type();
        do {
          SkipAnnotations();
          IdlField f;
          f.name = Identifier();
          f.type = type;
          f.dims = type.dims;
          for (auto d : Dims()) f.dims.push_back(d);
          def.fields.push_back(std::move(f));
          SkipAnnotations();
        } while (Accept(","));
        Expect(";");
      }
      Accept(";");
      if (reg_.structs_.count(name) == 0) reg_.struct_order_.push_back(name);
      reg_.structs_[name] = std::move(def);
      return;
    }
    if (w == "enum") {
      IdlEnum e;
      e.name = Scoped(Identifier());
      Expect("{");
      while (!Accept("}")) {
        SkipAnnotations();
        e.enumerators.push_back(Identifier());
        SkipAnnotations();
        if (!Accept(",")) {
          Expect("}");
          break;
        }
      }
      Accept(";");
      reg_.enums_[e.name] = std::move(e);
      return;
    }
    if (w == "typedef") {
      IdlType type = Type();
      const std::string name = Scoped(Identifier());
      for (auto d : Dims()) type.dims.push_back(d);
      Expect(";");
      reg_.typedefs_[name] = std::move(type);
      return;
    }
    if (w == "const") {  // not needed for decoding: skip
      while (Next() != ";") {
      }
      return;
    }
    Fail("unsupported IDL construct '" + w + "'");
  }

  IdlRegistry& reg_;
  std::vector<IdlToken> t_;
  std::size_t i_ = 0;
  std::vector<std::string> scope_;
};

void IdlRegistry::Parse(const std::string& text) { IdlParser(*this, Tokenize(text)).Run(); }

const IdlStruct* IdlRegistry::FindStruct(const std::string& name) const {
  auto it = structs_.find(name.rfind("::", 0) == 0 ? name.substr(2) : name);
  return it == structs_.end() ? nullptr : &it->second;
}

const IdlEnum* IdlRegistry::FindEnum(const std::string& name) const {
  auto it = enums_.find(name);
  return it == enums_.end() ? nullptr : &it->second;
}

// ---- columns ------------------------------------------------------------------------------------

namespace {

void ForEachIndex(const std::vector<std::uint32_t>& dims, const std::function<void(const std::string&)>& fn,
                  std::size_t level = 0, const std::string& suffix = "") {
  if (level == dims.size()) {
    fn(suffix);
    return;
  }
  for (std::uint32_t k = 0; k < dims[level]; ++k) {
    ForEachIndex(dims, fn, level + 1, suffix + "[" + std::to_string(k) + "]");
  }
}

}  // namespace

std::vector<std::string> IdlRegistry::Columns(const std::string& root) const {
  const IdlStruct* s = FindStruct(root);
  if (s == nullptr) throw IdlError("unknown struct " + root);
  std::vector<std::string> out;
  std::function<void(const IdlStruct&, const std::string&, int)> walk =
      [&](const IdlStruct& st, const std::string& prefix, int depth) {
        if (depth > 32) throw IdlError("struct nesting too deep (recursive type?)");
        for (const auto& f : st.fields) {
          ForEachIndex(f.dims, [&](const std::string& idx) {
            const std::string name = prefix + f.name + idx;
            if (f.type.kind == IdlKind::kStruct) {
              walk(structs_.at(f.type.name), name + ".", depth + 1);
            } else if (f.type.kind == IdlKind::kUnresolved) {
              throw IdlError("unknown type " + f.type.name + " of field " + name);
            } else {
              out.push_back(name);
            }
          });
        }
      };
  walk(*s, "", 0);
  return out;
}

// ---- CDR decoding -------------------------------------------------------------------------------

namespace {

class CdrCursor {
 public:
  CdrCursor(const std::uint8_t* data, std::size_t size) : p_(data), n_(size) {
    if (n_ < 4) throw IdlError("CDR payload shorter than its 4-byte encapsulation header");
    // Encapsulation: 0x0000 CDR big-endian, 0x0001 CDR little-endian (XCDR1 plain).
    if (p_[0] != 0 || (p_[1] != 0 && p_[1] != 1)) {
      char b[64];
      std::snprintf(b, sizeof b, "unsupported CDR encapsulation 0x%02x%02x", p_[0], p_[1]);
      throw IdlError(b);
    }
    little_ = p_[1] == 1;
    pos_ = 4;
  }
  void Align(std::size_t a) {
    const std::size_t rel = pos_ - 4;
    pos_ += (a - rel % a) % a;
  }
  std::uint64_t Uint(std::size_t size) {
    Align(size);
    Need(size);
    std::uint64_t v = 0;
    for (std::size_t k = 0; k < size; ++k) {
      const std::uint64_t b = p_[pos_ + k];
      v |= little_ ? b << (8 * k) : b << (8 * (size - 1 - k));
    }
    pos_ += size;
    return v;
  }
  std::string String() {
    const auto len = static_cast<std::uint32_t>(Uint(4));
    Need(len);
    std::string s(reinterpret_cast<const char*>(p_ + pos_), len);
    pos_ += len;
    if (!s.empty() && s.back() == '\0') s.pop_back();
    return s;
  }
  std::size_t left() const { return pos_ <= n_ ? n_ - pos_ : 0; }

 private:
  void Need(std::size_t k) const {
    if (pos_ > n_ || k > n_ - pos_) throw IdlError("CDR payload truncated");
  }
  const std::uint8_t* p_;
  std::size_t n_;
  std::size_t pos_ = 0;
  bool little_ = true;
};

std::string FormatDouble(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string CsvQuote(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::vector<std::string> IdlRegistry::Decode(const std::string& root, const std::uint8_t* data,
                                             std::size_t size) const {
  const IdlStruct* s = FindStruct(root);
  if (s == nullptr) throw IdlError("unknown struct " + root);
  CdrCursor cur(data, size);
  std::vector<std::string> out;

  std::function<std::string(const IdlType&)> scalar = [&](const IdlType& t) -> std::string {
    switch (t.kind) {
      case IdlKind::kBool:
        return cur.Uint(1) != 0 ? "1" : "0";
      case IdlKind::kChar:
      case IdlKind::kOctet:
      case IdlKind::kUint8:
        return std::to_string(cur.Uint(1));
      case IdlKind::kInt8:
        return std::to_string(static_cast<std::int8_t>(cur.Uint(1)));
      case IdlKind::kInt16:
        return std::to_string(static_cast<std::int16_t>(cur.Uint(2)));
      case IdlKind::kUint16:
        return std::to_string(cur.Uint(2));
      case IdlKind::kInt32:
        return std::to_string(static_cast<std::int32_t>(cur.Uint(4)));
      case IdlKind::kUint32:
        return std::to_string(cur.Uint(4));
      case IdlKind::kInt64:
        return std::to_string(static_cast<std::int64_t>(cur.Uint(8)));
      case IdlKind::kUint64:
        return std::to_string(cur.Uint(8));
      case IdlKind::kFloat: {
        const auto bits = static_cast<std::uint32_t>(cur.Uint(4));
        float f;
        std::memcpy(&f, &bits, 4);
        return FormatDouble(f);
      }
      case IdlKind::kDouble: {
        const std::uint64_t bits = cur.Uint(8);
        double d;
        std::memcpy(&d, &bits, 8);
        return FormatDouble(d);
      }
      case IdlKind::kString:
        return CsvQuote(cur.String());
      case IdlKind::kEnum: {
        const auto v = static_cast<std::uint32_t>(cur.Uint(4));
        const IdlEnum& e = enums_.at(t.name);
        return v < e.enumerators.size() ? e.enumerators[v] : std::to_string(v);
      }
      default:
        throw IdlError("cannot decode type " + t.name + " as a scalar");
    }
  };

  // A sequence becomes one column: its elements joined by ';' (struct elements are not supported).
  std::function<std::string(const IdlType&)> sequence = [&](const IdlType& t) -> std::string {
    const auto count = static_cast<std::uint32_t>(cur.Uint(4));
    if (count > cur.left()) throw IdlError("CDR sequence length exceeds the payload");
    std::string joined;
    for (std::uint32_t k = 0; k < count; ++k) {
      if (k > 0) joined += ';';
      if (t.element->kind == IdlKind::kStruct || t.element->kind == IdlKind::kSequence) {
        throw IdlError("sequences of structs/sequences are not supported by export");
      }
      joined += scalar(*t.element);
    }
    return CsvQuote(joined);
  };

  std::function<void(const IdlStruct&, int)> walk = [&](const IdlStruct& st, int depth) {
    if (depth > 32) throw IdlError("struct nesting too deep (recursive type?)");
    for (const auto& f : st.fields) {
      std::size_t count = 1;
      for (auto d : f.dims) count *= d;
      for (std::size_t k = 0; k < count; ++k) {
        if (f.type.kind == IdlKind::kStruct) {
          walk(structs_.at(f.type.name), depth + 1);
        } else if (f.type.kind == IdlKind::kSequence) {
          out.push_back(sequence(f.type));
        } else if (f.type.kind == IdlKind::kUnresolved) {
          throw IdlError("unknown type " + f.type.name + " of field " + f.name);
        } else {
          out.push_back(scalar(f.type));
        }
      }
    }
  };
  walk(*s, 0);
  return out;
}

// ---- catalog ------------------------------------------------------------------------------------

namespace {

std::vector<std::string> Includes(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto p = line.find_first_not_of(" \t");
    if (p == std::string::npos || line.compare(p, 8, "#include") != 0) continue;
    const auto a = line.find_first_of("\"<", p + 8);
    const auto b = a == std::string::npos ? a : line.find_first_of("\">", a + 1);
    if (b != std::string::npos) out.push_back(line.substr(a + 1, b - a - 1));
  }
  return out;
}

std::string StripIncludes(const std::string& text) {
  std::istringstream in(text);
  std::string out;
  std::string line;
  while (std::getline(in, line)) {
    const auto p = line.find_first_not_of(" \t");
    if (p != std::string::npos && line.compare(p, 8, "#include") == 0) continue;
    out += line;
    out += '\n';
  }
  return out;
}

}  // namespace

IdlCatalog::IdlCatalog(std::vector<std::pair<std::string, std::string>> files) {
  for (auto& [name, text] : files) files_[name] = std::move(text);
  for (const auto& [name, text] : files_) {
    IdlRegistry own;  // the file's own definitions (references to included types stay unresolved)
    try {
      own.Parse(StripIncludes(text));
    } catch (const IdlError&) {
      continue;
    }
    for (const auto& s : own.struct_names()) type_to_file_.emplace(s, name);
  }
}

std::string IdlCatalog::Inline(const std::string& file, std::vector<std::string>& done) const {
  for (const auto& d : done) {
    if (d == file) return "";
  }
  done.push_back(file);
  auto it = files_.find(file);
  if (it == files_.end()) return "";
  std::string out;
  for (const auto& inc : Includes(it->second)) out += Inline(inc, done);
  out += "// ---- " + file + "\n" + StripIncludes(it->second);
  return out;
}

std::string IdlCatalog::SelfContained(const std::string& type_name) const {
  auto it = type_to_file_.find(type_name);
  if (it == type_to_file_.end()) return "";
  std::vector<std::string> done;
  return Inline(it->second, done);
}

}  // namespace stork::bag
