#include "edgeflight/introspection/type_model.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>

namespace edgeflight::introspection {

std::size_t primitive_size(Primitive p) {
  switch (p) {
    case Primitive::kBool:
    case Primitive::kOctet:
    case Primitive::kChar:
    case Primitive::kInt8:
    case Primitive::kUInt8: return 1;
    case Primitive::kInt16:
    case Primitive::kUInt16: return 2;
    case Primitive::kInt32:
    case Primitive::kUInt32:
    case Primitive::kFloat32: return 4;
    case Primitive::kInt64:
    case Primitive::kUInt64:
    case Primitive::kFloat64: return 8;
  }
  return 1;
}

std::string_view primitive_name(Primitive p) {
  switch (p) {
    case Primitive::kBool: return "boolean";
    case Primitive::kOctet: return "octet";
    case Primitive::kChar: return "char";
    case Primitive::kInt8: return "int8";
    case Primitive::kUInt8: return "uint8";
    case Primitive::kInt16: return "short";
    case Primitive::kUInt16: return "unsigned short";
    case Primitive::kInt32: return "long";
    case Primitive::kUInt32: return "unsigned long";
    case Primitive::kInt64: return "long long";
    case Primitive::kUInt64: return "unsigned long long";
    case Primitive::kFloat32: return "float";
    case Primitive::kFloat64: return "double";
  }
  return "?";
}

const std::string* EnumDef::name_of(std::uint32_t value) const {
  for (const auto& [n, v] : enumerators)
    if (v == value) return &n;
  return nullptr;
}

std::optional<std::uint32_t> EnumDef::value_of(std::string_view n) const {
  for (const auto& [name, v] : enumerators)
    if (name == n) return v;
  return std::nullopt;
}

namespace {

struct Token {
  enum class Kind { kIdent, kNumber, kString, kChar, kPunct, kEnd } kind = Kind::kEnd;
  std::string text;
  int line = 1;
};

class Lexer {
 public:
  Lexer(std::string_view file, std::string_view text) : file_(file), text_(text) {}

  std::vector<Token> run() {
    std::vector<Token> out;
    while (true) {
      skip_space_and_comments();
      Token t;
      t.line = line_;
      if (pos_ >= text_.size()) {
        out.push_back(t);
        return out;
      }
      const char c = text_[pos_];
      if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
        t.kind = Token::Kind::kIdent;
        while (pos_ < text_.size() &&
               (std::isalnum(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '_'))
          t.text += text_[pos_++];
      } else if (std::isdigit(static_cast<unsigned char>(c)) ||
                 (c == '.' && pos_ + 1 < text_.size() && std::isdigit(static_cast<unsigned char>(text_[pos_ + 1])))) {
        t.kind = Token::Kind::kNumber;
        while (pos_ < text_.size() &&
               (std::isalnum(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '.' ||
                ((text_[pos_] == '+' || text_[pos_] == '-') && (text_[pos_ - 1] == 'e' || text_[pos_ - 1] == 'E') &&
                 t.text.rfind("0x", 0) != 0)))
          t.text += text_[pos_++];
      } else if (c == '"' || c == '\'') {
        t.kind = c == '"' ? Token::Kind::kString : Token::Kind::kChar;
        ++pos_;
        while (pos_ < text_.size() && text_[pos_] != c) {
          if (text_[pos_] == '\\' && pos_ + 1 < text_.size()) ++pos_;
          if (text_[pos_] == '\n') ++line_;
          t.text += text_[pos_++];
        }
        if (pos_ >= text_.size()) fail("unterminated literal");
        ++pos_;
      } else if (c == ':' && pos_ + 1 < text_.size() && text_[pos_ + 1] == ':') {
        t.kind = Token::Kind::kPunct;
        t.text = "::";
        pos_ += 2;
      } else if (std::string_view("{}[]<>();,=:*/+-%()@|&^~").find(c) != std::string_view::npos) {
        t.kind = Token::Kind::kPunct;
        t.text = std::string(1, c);
        ++pos_;
      } else {
        fail(std::string("unexpected character '") + c + "'");
      }
      out.push_back(std::move(t));
    }
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw ParseError(std::string(file_) + ".idl:" + std::to_string(line_) + ": " + what);
  }
  void skip_space_and_comments() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') {
        ++line_;
        ++pos_;
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        ++pos_;
      } else if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '/') {
        while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
      } else if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '*') {
        const auto end = text_.find("*/", pos_ + 2);
        if (end == std::string_view::npos) fail("unterminated /* comment");
        line_ += static_cast<int>(std::count(text_.begin() + static_cast<std::ptrdiff_t>(pos_),
                                             text_.begin() + static_cast<std::ptrdiff_t>(end), '\n'));
        pos_ = end + 2;
      } else if (c == '#') {  // preprocessor lines (#pragma, #include guards) carry no types
        while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
      } else {
        return;
      }
    }
  }

  std::string_view file_;
  std::string_view text_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

struct ConstValue {
  bool is_integer = true;
  std::int64_t i = 0;
  double d = 0.0;
  std::string s;
};

class Parser {
 public:
  Parser(std::string_view file, std::vector<Token> tokens, TypeRegistry& registry)
      : file_(file), tokens_(std::move(tokens)), registry_(registry) {}

  void run() {
    while (!at_end()) definition();
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw ParseError(std::string(file_) + ".idl:" + std::to_string(peek().line) + ": " + what +
                     (peek().kind == Token::Kind::kEnd ? " (at end of file)" : " (at '" + peek().text + "')"));
  }
  const Token& peek(std::size_t ahead = 0) const {
    return tokens_[std::min(pos_ + ahead, tokens_.size() - 1)];
  }
  bool at_end() const { return peek().kind == Token::Kind::kEnd; }
  bool is(std::string_view text) const {
    return (peek().kind == Token::Kind::kPunct || peek().kind == Token::Kind::kIdent) && peek().text == text;
  }
  bool accept(std::string_view text) {
    if (!is(text)) return false;
    ++pos_;
    return true;
  }
  void expect(std::string_view text) {
    if (!accept(text)) fail("expected '" + std::string(text) + "'");
  }
  std::string identifier() {
    if (peek().kind != Token::Kind::kIdent) fail("expected an identifier");
    return tokens_[pos_++].text;
  }
  std::string scoped(const std::string& name) const {
    std::string s;
    for (const auto& m : scope_) s += m + "::";
    return s + name;
  }

  void skip_annotations() {
    while (accept("@")) {
      identifier();
      while (accept("::")) identifier();
      if (accept("(")) {
        int depth = 1;
        while (depth > 0) {
          if (at_end()) fail("unterminated annotation");
          if (is("(")) ++depth;
          if (is(")")) --depth;
          ++pos_;
        }
      }
    }
  }

  // Schema texts may come from foreign files: bound the recursion they can cause.
  struct DepthGuard {
    explicit DepthGuard(Parser& p) : parser(p) {
      if (++parser.depth_ > 64) parser.fail("nesting too deep");
    }
    ~DepthGuard() { --parser.depth_; }
    Parser& parser;
  };

  void definition() {
    const DepthGuard guard(*this);
    skip_annotations();
    if (accept("module")) {
      scope_.push_back(identifier());
      expect("{");
      while (!accept("}")) {
        if (at_end()) fail("missing '}' of module");
        definition();
      }
      scope_.pop_back();
    } else if (accept("struct")) {
      struct_def();
    } else if (accept("enum")) {
      enum_def();
    } else if (accept("const")) {
      const_def();
    } else if (accept("typedef")) {
      TypeSpec base = type_spec();
      do {
        const std::string name = identifier();
        registry_.add_typedef(scoped(name), with_array_dims(base));
      } while (accept(","));
    } else {
      fail("expected module, struct, enum, const or typedef");
    }
    expect(";");
  }

  void struct_def() {
    StructDef def;
    def.scoped_name = scoped(identifier());
    def.file = std::string(file_);
    if (accept(";")) {  // forward declaration
      --pos_;
      return;
    }
    if (accept(":")) fail("struct inheritance is not supported");
    expect("{");
    while (!accept("}")) {
      if (at_end()) fail("missing '}' of struct");
      skip_annotations();
      TypeSpec base = type_spec();
      do {
        Field f;
        f.name = identifier();
        skip_annotations();
        f.type = with_array_dims(base);
        for (const auto& other : def.fields)
          if (other.name == f.name) fail("duplicate field '" + f.name + "'");
        def.fields.push_back(std::move(f));
      } while (accept(","));
      expect(";");
    }
    registry_.add_struct(std::move(def));
  }

  TypeSpec with_array_dims(const TypeSpec& base) {
    std::vector<std::uint32_t> dims;
    while (accept("[")) {
      dims.push_back(positive_bound());
      expect("]");
    }
    if (dims.empty()) return base;
    TypeSpec arr;
    arr.kind = TypeSpec::Kind::kArray;
    arr.dims = std::move(dims);
    arr.element = std::make_shared<TypeSpec>(base);
    return arr;
  }

  void enum_def() {
    EnumDef def;
    def.scoped_name = scoped(identifier());
    def.file = std::string(file_);
    expect("{");
    std::uint32_t next = 0;
    while (true) {
      skip_annotations();
      const std::string name = identifier();
      for (const auto& e : def.enumerators)
        if (e.first == name) fail("duplicate enumerator '" + name + "'");
      def.enumerators.emplace_back(name, next++);
      // Enumerators live in the enclosing scope in IDL, so constants can refer to them.
      ConstDef c;
      c.scoped_name = scoped(name);
      c.type.primitive = Primitive::kUInt32;
      c.file = std::string(file_);
      c.enum_name = def.scoped_name;
      c.integer = def.enumerators.back().second;
      registry_.add_const(c);
      if (!accept(",")) break;
      if (is("}")) break;
    }
    expect("}");
    registry_.add_enum(std::move(def));
  }

  void const_def() {
    TypeSpec type = type_spec();
    ConstDef def;
    def.scoped_name = scoped(identifier());
    def.type = type;
    def.file = std::string(file_);
    expect("=");
    const ConstValue v = expression();
    if (type.kind == TypeSpec::Kind::kString) {
      def.is_integer = false;
      def.text = v.s;
    } else if (type.kind == TypeSpec::Kind::kPrimitive &&
               (type.primitive == Primitive::kFloat32 || type.primitive == Primitive::kFloat64)) {
      def.is_integer = false;
      def.real = v.is_integer ? static_cast<double>(v.i) : v.d;
    } else {
      if (!v.is_integer) fail("integer constant expected");
      def.integer = v.i;
    }
    registry_.add_const(std::move(def));
  }

  std::uint32_t positive_bound() {
    const ConstValue v = expression();
    if (!v.is_integer || v.i <= 0 || v.i > 0xFFFFFFFFll) fail("bound must be a positive integer");
    return static_cast<std::uint32_t>(v.i);
  }

  // Expressions: + - * / % and parentheses over integer/float literals and named constants.
  ConstValue expression() { return additive(); }
  ConstValue additive() {
    ConstValue l = multiplicative();
    while (is("+") || is("-")) {
      const bool plus = tokens_[pos_++].text == "+";
      const ConstValue r = multiplicative();
      l = arith(l, r, plus ? '+' : '-');
    }
    return l;
  }
  ConstValue multiplicative() {
    ConstValue l = unary();
    while (is("*") || is("/") || is("%")) {
      const char op = tokens_[pos_++].text[0];
      const ConstValue r = unary();
      l = arith(l, r, op);
    }
    return l;
  }
  ConstValue arith(const ConstValue& l, const ConstValue& r, char op) {
    ConstValue out;
    if (l.is_integer && r.is_integer) {
      if ((op == '/' || op == '%') && r.i == 0) fail("division by zero in constant");
      switch (op) {
        case '+': out.i = l.i + r.i; break;
        case '-': out.i = l.i - r.i; break;
        case '*': out.i = l.i * r.i; break;
        case '/': out.i = l.i / r.i; break;
        default: out.i = l.i % r.i; break;
      }
      return out;
    }
    out.is_integer = false;
    const double a = l.is_integer ? static_cast<double>(l.i) : l.d;
    const double b = r.is_integer ? static_cast<double>(r.i) : r.d;
    switch (op) {
      case '+': out.d = a + b; break;
      case '-': out.d = a - b; break;
      case '*': out.d = a * b; break;
      case '/': out.d = a / b; break;
      default: fail("'%' needs integers");
    }
    return out;
  }
  ConstValue unary() {
    const DepthGuard guard(*this);
    if (accept("-")) {
      ConstValue v = unary();
      if (v.is_integer) v.i = -v.i; else v.d = -v.d;
      return v;
    }
    if (accept("+")) return unary();
    if (accept("(")) {
      ConstValue v = expression();
      expect(")");
      return v;
    }
    const Token& t = peek();
    ConstValue v;
    if (t.kind == Token::Kind::kNumber) {
      ++pos_;
      std::string text = t.text;
      while (!text.empty() && (text.back() == 'l' || text.back() == 'L' || text.back() == 'u' || text.back() == 'U'))
        text.pop_back();
      const bool is_hex = text.rfind("0x", 0) == 0 || text.rfind("0X", 0) == 0;
      if (!is_hex && text.find_first_of(".eEdD") != std::string::npos) {
        while (!text.empty() && (text.back() == 'd' || text.back() == 'D' || text.back() == 'f' || text.back() == 'F'))
          text.pop_back();
        v.is_integer = false;
        try {
          v.d = std::stod(text);
        } catch (...) {
          fail("bad number");
        }
      } else {
        try {
          std::size_t used = 0;
          v.i = static_cast<std::int64_t>(std::stoull(text, &used, 0));
          if (used != text.size()) fail("bad integer");
        } catch (const ParseError&) {
          throw;
        } catch (...) {
          fail("bad integer");
        }
      }
      return v;
    }
    if (t.kind == Token::Kind::kString) {
      ++pos_;
      v.is_integer = false;
      v.s = t.text;
      return v;
    }
    if (t.kind == Token::Kind::kChar) {
      ++pos_;
      v.i = t.text.empty() ? 0 : static_cast<unsigned char>(t.text[0]);
      return v;
    }
    if (is("TRUE") || is("FALSE")) {
      v.i = tokens_[pos_++].text == "TRUE" ? 1 : 0;
      return v;
    }
    const std::string name = scoped_name();
    const ConstDef* c = resolve<ConstDef>(name, [this](const std::string& n) { return registry_.find_const(n); });
    if (c == nullptr) fail("unknown constant '" + name + "'");
    v.is_integer = c->is_integer && c->text.empty();
    v.i = c->integer;
    v.d = c->real;
    v.s = c->text;
    return v;
  }

  std::string scoped_name() {
    std::string name;
    if (accept("::")) name = "::";
    name += identifier();
    while (accept("::")) name += "::" + identifier();
    return name;
  }

  // IDL name resolution: innermost enclosing scope first, then outwards; "::x" is absolute.
  template <class T, class Find>
  const T* resolve(const std::string& name, Find find) const {
    if (name.rfind("::", 0) == 0) return find(name.substr(2));
    for (std::size_t depth = scope_.size() + 1; depth-- > 0;) {
      std::string candidate;
      for (std::size_t k = 0; k < depth; ++k) candidate += scope_[k] + "::";
      candidate += name;
      if (const T* found = find(candidate)) return found;
    }
    return nullptr;
  }

  TypeSpec primitive(Primitive p) {
    TypeSpec t;
    t.kind = TypeSpec::Kind::kPrimitive;
    t.primitive = p;
    return t;
  }

  TypeSpec type_spec() {
    const DepthGuard guard(*this);
    if (accept("unsigned")) {
      if (accept("short")) return primitive(Primitive::kUInt16);
      if (accept("long")) return primitive(accept("long") ? Primitive::kUInt64 : Primitive::kUInt32);
      fail("expected short or long after unsigned");
    }
    if (accept("short")) return primitive(Primitive::kInt16);
    if (accept("long")) {
      if (is("double")) fail("long double is not supported");
      return primitive(accept("long") ? Primitive::kInt64 : Primitive::kInt32);
    }
    static const std::pair<std::string_view, Primitive> kSimple[] = {
        {"boolean", Primitive::kBool},   {"octet", Primitive::kOctet},     {"char", Primitive::kChar},
        {"float", Primitive::kFloat32},  {"double", Primitive::kFloat64},  {"int8", Primitive::kInt8},
        {"uint8", Primitive::kUInt8},    {"int16", Primitive::kInt16},     {"uint16", Primitive::kUInt16},
        {"int32", Primitive::kInt32},    {"uint32", Primitive::kUInt32},   {"int64", Primitive::kInt64},
        {"uint64", Primitive::kUInt64}};
    for (const auto& [word, p] : kSimple)
      if (accept(word)) return primitive(p);
    if (is("wstring") || is("wchar")) fail("wide characters are not supported");
    if (accept("string")) {
      TypeSpec t;
      t.kind = TypeSpec::Kind::kString;
      if (accept("<")) {
        t.bound = positive_bound();
        expect(">");
      }
      return t;
    }
    if (accept("sequence")) {
      expect("<");
      TypeSpec t;
      t.kind = TypeSpec::Kind::kSequence;
      t.element = std::make_shared<TypeSpec>(type_spec());
      if (accept(",")) t.bound = positive_bound();
      expect(">");
      return t;
    }
    const std::string name = scoped_name();
    if (const auto* s = resolve<StructDef>(name, [this](const std::string& n) { return registry_.find_struct(n); })) {
      TypeSpec t;
      t.kind = TypeSpec::Kind::kStruct;
      t.name = s->scoped_name;
      return t;
    }
    if (const auto* e = resolve<EnumDef>(name, [this](const std::string& n) { return registry_.find_enum(n); })) {
      TypeSpec t;
      t.kind = TypeSpec::Kind::kEnum;
      t.name = e->scoped_name;
      return t;
    }
    if (const auto* td = resolve<TypeSpec>(name, [this](const std::string& n) { return registry_.find_typedef(n); }))
      return *td;
    --pos_;
    fail("unknown type '" + name + "'");
  }

  std::string_view file_;
  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
  std::vector<std::string> scope_;
  TypeRegistry& registry_;
  int depth_ = 0;
};

}  // namespace

void TypeRegistry::add_idl(std::string_view file_name, std::string_view text) {
  // Parse into a copy so a broken file leaves the registry as it was.
  TypeRegistry staged = *this;
  Parser(file_name, Lexer(file_name, text).run(), staged).run();
  staged.file_texts_[std::string(file_name)] = std::string(text);
  *this = std::move(staged);
}

void TypeRegistry::add_struct(StructDef def) {
  if (structs_.count(def.scoped_name) || enums_.count(def.scoped_name))
    throw ParseError(def.file + ".idl: type '" + def.scoped_name + "' defined twice");
  structs_.emplace(def.scoped_name, std::move(def));
}
void TypeRegistry::add_enum(EnumDef def) {
  if (structs_.count(def.scoped_name) || enums_.count(def.scoped_name))
    throw ParseError(def.file + ".idl: type '" + def.scoped_name + "' defined twice");
  enums_.emplace(def.scoped_name, std::move(def));
}
void TypeRegistry::add_const(ConstDef def) { consts_[def.scoped_name] = std::move(def); }
void TypeRegistry::add_typedef(const std::string& scoped_name, TypeSpec spec) { typedefs_[scoped_name] = std::move(spec); }

const StructDef* TypeRegistry::find_struct(std::string_view scoped_name) const {
  const auto it = structs_.find(scoped_name);
  return it == structs_.end() ? nullptr : &it->second;
}
const EnumDef* TypeRegistry::find_enum(std::string_view scoped_name) const {
  const auto it = enums_.find(scoped_name);
  return it == enums_.end() ? nullptr : &it->second;
}
const ConstDef* TypeRegistry::find_const(std::string_view scoped_name) const {
  const auto it = consts_.find(scoped_name);
  return it == consts_.end() ? nullptr : &it->second;
}
const TypeSpec* TypeRegistry::find_typedef(std::string_view scoped_name) const {
  const auto it = typedefs_.find(scoped_name);
  return it == typedefs_.end() ? nullptr : &it->second;
}

std::vector<std::string> TypeRegistry::struct_names() const {
  std::vector<std::string> names;
  for (const auto& [n, d] : structs_) names.push_back(n);
  return names;
}

std::vector<std::string> TypeRegistry::const_names() const {
  std::vector<std::string> names;
  for (const auto& [n, d] : consts_) names.push_back(n);
  return names;
}

std::string TypeRegistry::normalize_name(std::string_view type_name) {
  std::string n(type_name);
  if (n.rfind("::", 0) == 0) n.erase(0, 2);
  // ROS 2 / DDS-XTypes spell generated types as "pkg::msg::dds_::Name_".
  const auto dds = n.find("dds_::");
  if (dds != std::string::npos) {
    n.erase(dds, 6);
    if (!n.empty() && n.back() == '_') n.pop_back();
  }
  return n;
}

std::optional<std::string> TypeRegistry::schema_text(std::string_view type_name) const {
  const StructDef* def = find_struct(normalize_name(type_name));
  if (def == nullptr) return std::nullopt;
  const auto it = file_texts_.find(def->file);
  if (it == file_texts_.end()) return std::nullopt;
  return it->second;
}

}  // namespace edgeflight::introspection
