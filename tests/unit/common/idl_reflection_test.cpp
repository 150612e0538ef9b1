// The IDL reflection: parsing our IDL and the wider subset, errors, and the omgidl schemas it
// writes, checked against the text embed_idl.cmake scans and against a reparse.
#include <gtest/gtest.h>

#include <cctype>
#include <set>
#include <string>
#include <vector>

#include "cdr_test_messages.hpp"

namespace {

using namespace milepost::cdr_test;

// The struct names found by the same textual scan embed_idl.cmake does for types.hpp, so the
// registry is checked against something other than its own parser.
std::set<std::string> structs_in_idl_text() {
  auto ident = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  std::set<std::string> names;
  for (const auto& f : msg::idl_files()) {
    const std::string& t = f.text;
    for (size_t p = t.find("struct"); p != std::string::npos; p = t.find("struct", p + 1)) {
      size_t q = p + 6;
      if ((p > 0 && ident(t[p - 1])) || q >= t.size() || !std::isspace(static_cast<unsigned char>(t[q]))) continue;
      while (q < t.size() && std::isspace(static_cast<unsigned char>(t[q]))) ++q;
      size_t e = q;
      while (e < t.size() && ident(t[e])) ++e;
      if (e > q) names.insert(t.substr(q, e - q));
    }
  }
  return names;
}

// Structural equality of two declarations (from different registries).
void expect_equivalent(const idl::Decl& a, const idl::Decl& b);

void expect_equivalent(const idl::TypeSpec& a, const idl::TypeSpec& b, const std::string& where) {
  ASSERT_EQ(static_cast<int>(a.kind), static_cast<int>(b.kind)) << where;
  EXPECT_EQ(static_cast<int>(a.primitive), static_cast<int>(b.primitive)) << where;
  EXPECT_EQ(a.bound.value, b.bound.value) << where;
  ASSERT_EQ(a.dims.size(), b.dims.size()) << where;
  for (size_t i = 0; i < a.dims.size(); ++i) EXPECT_EQ(a.dims[i].value, b.dims[i].value) << where;
  ASSERT_EQ(a.element == nullptr, b.element == nullptr) << where;
  if (a.element) expect_equivalent(*a.element, *b.element, where + "<element>");
  ASSERT_EQ(a.decl == nullptr, b.decl == nullptr) << where;
  if (a.decl) expect_equivalent(*a.decl, *b.decl);
}

void expect_equivalent(const idl::Decl& a, const idl::Decl& b) {
  ASSERT_EQ(a.qualified, b.qualified);
  EXPECT_EQ(static_cast<int>(a.kind), static_cast<int>(b.kind)) << a.qualified;
  ASSERT_EQ(a.members.size(), b.members.size()) << a.qualified;
  for (size_t i = 0; i < a.members.size(); ++i) {
    EXPECT_EQ(a.members[i].name, b.members[i].name) << a.qualified;
    expect_equivalent(a.members[i].type, b.members[i].type, a.qualified + "." + a.members[i].name);
  }
  ASSERT_EQ(a.enumerators.size(), b.enumerators.size()) << a.qualified;
  for (size_t i = 0; i < a.enumerators.size(); ++i) {
    EXPECT_EQ(a.enumerators[i].name, b.enumerators[i].name) << a.qualified;
    EXPECT_EQ(a.enumerators[i].value, b.enumerators[i].value) << a.qualified;
  }
  if (a.kind == idl::Decl::Kind::Typedef || a.kind == idl::Decl::Kind::Const)
    expect_equivalent(a.type, b.type, a.qualified);
  EXPECT_TRUE(a.value == b.value) << a.qualified;
}


// ---------------------------------------------------------------------------------------------
// Parsing

TEST(IdlParser, ParsesEveryEmbeddedFile) {
  const auto& files = msg::idl_files();
  ASSERT_GE(files.size(), 6u);
  for (const auto& f : files) {
    // This file first, so its own #includes are what pulls in the others.
    std::vector<msg::IdlFile> set = {f};
    for (const auto& o : files)
      if (o.name != f.name) set.push_back(o);
    idl::TypeRegistry r(set);
    size_t from_file = 0;
    for (const idl::Decl* d : r.decls()) from_file += d->file == f.name;
    EXPECT_GT(from_file, 0u) << f.name << " declares nothing";
  }
}

TEST(TypeRegistry, FindsEveryStructByEitherNameForm) {
  std::set<std::string> expected = structs_in_idl_text();
  ASSERT_GE(expected.size(), 19u);
  for (const auto& name : expected) {
    const idl::Decl* a = reg().find("milepost::msg::" + name);
    ASSERT_NE(a, nullptr) << name;
    EXPECT_EQ(a->kind, idl::Decl::Kind::Struct) << name;
    EXPECT_EQ(reg().find("milepost/msg/" + name), a) << name;
    EXPECT_EQ(reg().find("::milepost::msg::" + name), a) << name;
  }
  EXPECT_EQ(reg().structs().size(), expected.size());
  EXPECT_EQ(reg().find("milepost::msg::NoSuchType"), nullptr);
  EXPECT_THROW(reg().get("milepost::msg::NoSuchType"), idl::IdlError);
  EXPECT_THROW(reg().get_struct("milepost::msg::LocalizationStatus"), idl::IdlError);
}

TEST(TypeRegistry, DescribesMembersAsWritten) {
  const idl::Decl& lidar = reg().get_struct("milepost::msg::LidarPose");
  ASSERT_NE(lidar.member("covariance"), nullptr);
  const idl::TypeSpec& cov = lidar.member("covariance")->type;
  EXPECT_EQ(cov.kind, idl::TypeSpec::Kind::Array);
  ASSERT_EQ(cov.dims.size(), 1u);
  EXPECT_EQ(cov.dims[0].value, 36u);
  EXPECT_EQ(cov.element->primitive, idl::Primitive::Float64);
  EXPECT_EQ(lidar.member("status")->type.decl, reg().find("milepost::msg::LocalizationStatus"));
  EXPECT_EQ(lidar.member("header")->type.decl->member("stamp")->type.decl->qualified, "milepost::msg::Time");
  EXPECT_EQ(lidar.file, "Localization.idl");

  const idl::Decl& cloud = reg().get_struct("milepost::msg::PointCloud");
  const idl::TypeSpec& x = cloud.member("x")->type;
  EXPECT_EQ(x.kind, idl::TypeSpec::Kind::Sequence);
  EXPECT_EQ(x.bound.value, 0u);
  EXPECT_EQ(x.element->primitive, idl::Primitive::Float32);
  EXPECT_EQ(cloud.member("ring")->type.element->primitive, idl::Primitive::UInt16);
  EXPECT_EQ(cloud.member("unit")->type.element->primitive, idl::Primitive::Octet);

  const idl::Decl& reason = reg().get("milepost::msg::StatusReason");
  ASSERT_EQ(reason.enumerators.size(), 10u);
  EXPECT_EQ(reason.enumerators[9].name, "REASON_COVARIANCE_TOO_LARGE");
  EXPECT_EQ(reason.enumerators[9].value, 9u);

  const idl::Decl& max_points = reg().get("milepost::msg::POINT_CLOUD_MAX_POINTS");
  EXPECT_EQ(max_points.kind, idl::Decl::Kind::Const);
  EXPECT_TRUE(max_points.value == idl::ConstValue(uint64_t{300000}));
}

TEST(IdlParser, ReadsTheWiderIdlSubset) {
  idl::TypeRegistry r({{"base.idl", R"idl(
#ifndef BASE_IDL
#define BASE_IDL
#pragma once
module base { const long N = 0x4; /* block
  comment */ const unsigned long long BIG = 18446744073709551615; };
#endif
)idl"},
                       {"wide.idl", R"idl(// line comment
#include "idl/base.idl"
module outer {
  module inner {
    const unsigned long M = base::N << 1 | 1;   // 9
    const double HALF = 1.0 / 2;
    const string NAME = "a" "b";
    const boolean YES = TRUE;
    typedef double Mat3[3][3];
    typedef sequence<long, M> Ints;
    struct Fwd;
    enum Color { @value(3) RED, GREEN, @value(10) BLUE };
    @topic(name = "x (y)", platform = "*")
    struct All {
      @key int8 a; uint8 b; int16 c; uint16 d; int32 e; uint32 f; int64 g; uint64 h;
      short s; unsigned short us; long l; unsigned long ul; long long ll; unsigned long long ull;
      float fl; double db; boolean bo; octet oc; char ch;
      string<M> bounded;
      @verbatim(language = "comment", text = "has ) inside")
      sequence<sequence<long>> nested;
      sequence<float, ::base::N> small;
      double grid[2][base::N];
      Mat3 r, q[2];
      Ints ints;
      Color color;
    };
  };
  struct User { inner::All all; ::outer::inner::Color c; };
};

)idl"}});
  const idl::Decl& all = r.get_struct("outer::inner::All");
  ASSERT_EQ(all.members.size(), 27u);
  const std::vector<idl::Primitive> prims = {
      idl::Primitive::Int8,   idl::Primitive::UInt8,  idl::Primitive::Int16,   idl::Primitive::UInt16,
      idl::Primitive::Int32,  idl::Primitive::UInt32, idl::Primitive::Int64,   idl::Primitive::UInt64,
      idl::Primitive::Int16,  idl::Primitive::UInt16, idl::Primitive::Int32,   idl::Primitive::UInt32,
      idl::Primitive::Int64,  idl::Primitive::UInt64, idl::Primitive::Float32, idl::Primitive::Float64,
      idl::Primitive::Bool,   idl::Primitive::Octet,  idl::Primitive::Char};
  for (size_t i = 0; i < prims.size(); ++i) {
    EXPECT_EQ(all.members[i].type.kind, idl::TypeSpec::Kind::Primitive) << all.members[i].name;
    EXPECT_EQ(all.members[i].type.primitive, prims[i]) << all.members[i].name;
  }
  EXPECT_EQ(all.member("bounded")->type.primitive, idl::Primitive::String);
  EXPECT_EQ(all.member("bounded")->type.bound.value, 9u);
  EXPECT_EQ(all.member("bounded")->type.bound.constant, r.find("outer::inner::M"));
  const idl::TypeSpec& nested = all.member("nested")->type;
  EXPECT_EQ(nested.kind, idl::TypeSpec::Kind::Sequence);
  EXPECT_EQ(nested.element->kind, idl::TypeSpec::Kind::Sequence);
  EXPECT_EQ(all.member("small")->type.bound.value, 4u);
  const idl::TypeSpec& grid = all.member("grid")->type;
  ASSERT_EQ(grid.dims.size(), 2u);
  EXPECT_EQ(grid.dims[0].value, 2u);
  EXPECT_EQ(grid.dims[1].value, 4u);
  const idl::TypeSpec& q = all.member("q")->type;
  ASSERT_EQ(q.kind, idl::TypeSpec::Kind::Array);
  EXPECT_EQ(idl::resolve(*q.element).dims.size(), 2u);
  EXPECT_EQ(idl::resolve(all.member("r")->type).dims[1].value, 3u);
  EXPECT_EQ(idl::resolve(all.member("ints")->type).bound.value, 9u);

  const idl::Decl& color = r.get("outer::inner::Color");
  ASSERT_EQ(color.enumerators.size(), 3u);
  EXPECT_EQ(color.enumerators[0].value, 3u);
  EXPECT_EQ(color.enumerators[1].value, 4u);
  EXPECT_EQ(color.enumerators[2].value, 10u);
  EXPECT_EQ(r.get("outer::User").member("c")->type.decl, &color);

  EXPECT_TRUE(r.get("base::BIG").value == idl::ConstValue(std::numeric_limits<uint64_t>::max()));
  EXPECT_TRUE(r.get("outer::inner::HALF").value == idl::ConstValue(0.5));
  EXPECT_TRUE(r.get("outer::inner::NAME").value == idl::ConstValue(std::string("ab")));
  EXPECT_TRUE(r.get("outer::inner::YES").value == idl::ConstValue(true));
  EXPECT_EQ(r.find("outer::inner::Fwd"), nullptr);  // a forward declaration declares nothing yet
}

TEST(IdlParser, IncludesResolveByPathThenFileNameAndCyclesAreErrors) {
  // Two files named T.idl: the include's path decides which one is read.
  idl::TypeRegistry r({{"b/T.idl", "module b { struct T { long x; }; };"},
                       {"a/T.idl", "module a { struct T { double y; }; };"},
                       {"main.idl", "#include \"a/T.idl\"\nmodule m { struct S { a::T t; }; };"}});
  EXPECT_EQ(r.get("a::T").file, "a/T.idl");
  EXPECT_EQ(r.get_struct("m::S").member("t")->type.decl, r.find("a::T"));

  try {
    idl::TypeRegistry({{"x.idl", "#include \"y.idl\"\n"}, {"y.idl", "\n#include \"x.idl\"\n"}});
    ADD_FAILURE() << "an include cycle was accepted";
  } catch (const idl::IdlError& e) {
    EXPECT_EQ(e.file(), "y.idl") << e.what();
    EXPECT_EQ(e.line(), 2) << e.what();
    EXPECT_NE(std::string(e.what()).find("cycle"), std::string::npos) << e.what();
  }
}

TEST(IdlParser, ErrorsNameFileAndLine) {
  struct Bad {
    const char* text;
    int line;
    const char* says;
  };
  const std::vector<Bad> cases = {
      {"module m {\n  struct S {\n    Unknown u;\n  };\n};\n", 3, "unknown type 'Unknown'"},
      {"module m {\n  struct S {\n    long a\n  };\n};\n", 4, "expected ';'"},
      {"module m {\n  union U switch (long) { case 1: long a; };\n};\n", 2, "not supported"},
      {"#include \"Missing.idl\"\n", 1, "cannot include 'Missing.idl'"},
      {"struct S { long a; };\n\nstruct S { long b; };\n", 3, "already declared at test.idl:1"},
      {"struct S { long a; long a; };\n", 1, "two members named 'a'"},
      {"/* never closed\n struct S {};", 1, "unterminated"},
      {"struct S {\n  double m[0];\n};\n", 2, "array dimension"},
      {"const octet X = 300;\n", 1, "fits octet"},
      {"struct S { long double d; };\n", 1, "long double"},
      {"struct S : Base { long a; };\n", 1, "inheritance"},
      {"module m {\n  struct S { long a; };\n", 3, "missing '}'"},
      {"struct S { S inner; };\n", 1, "unknown type 'S'"},
  };
  for (const auto& c : cases) {
    try {
      registry_of(c.text);
      ADD_FAILURE() << "no error for: " << c.text;
    } catch (const idl::IdlError& e) {
      EXPECT_EQ(e.file(), "test.idl") << c.text;
      EXPECT_EQ(e.line(), c.line) << e.what();
      EXPECT_NE(std::string(e.what()).find("test.idl:" + std::to_string(c.line)), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos) << e.what();
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Schemas

TEST(OmgidlSchema, LidarPoseListsItsDependenciesFirst) {
  const std::string s = idl::omgidl_schema("milepost::msg::LidarPose");
  auto at = [&](const std::string& what) {
    size_t p = s.find(what);
    EXPECT_NE(p, std::string::npos) << what << " missing from\n" << s;
    return p;
  };
  size_t lidar = at("struct LidarPose {");
  for (const char* dep : {"struct Time {", "struct Header {", "struct Vector3 {", "struct Quaternion {",
                          "struct Pose {", "struct Marginal {", "struct LikelihoodDiagnostics {",
                          "enum LocalizationStatus {", "enum StatusReason {", "enum LocalizerMode {"})
    EXPECT_LT(at(dep), lidar) << dep;
  EXPECT_LT(at("struct Time {"), at("struct Header {"));
  EXPECT_LT(at("struct Marginal {"), at("struct LikelihoodDiagnostics {"));
  EXPECT_EQ(s.find("#include"), std::string::npos);
  EXPECT_EQ(s.find("struct Twist"), std::string::npos) << "Twist is not used by LidarPose";
  EXPECT_EQ(s.find("struct LidarPose"), s.rfind("struct LidarPose")) << "declared once";
  EXPECT_NE(s.find("module milepost {\n  module msg {\n    struct Time {"), std::string::npos) << s;
  EXPECT_NE(s.find("double covariance[36];"), std::string::npos) << s;
  EXPECT_NE(s.find("sequence<float> yaw_pdf;"), std::string::npos) << s;
}

TEST(OmgidlSchema, EveryStructSchemaReparsesToTheSameType) {
  for (const idl::Decl* d : reg().structs()) {
    SCOPED_TRACE(d->qualified);
    const std::string s = reg().omgidl_schema(d->qualified);
    idl::TypeRegistry r = registry_of(s);  // throws if a dependency came after its use
    expect_equivalent(r.get_struct(d->qualified), *d);
    for (const idl::Decl* dep : r.decls()) expect_equivalent(*dep, reg().get(dep->qualified));
  }
}

TEST(OmgidlSchema, KeepsConstantsTypedefsAndEnumValues) {
  idl::TypeRegistry r = registry_of(R"(
module a { const unsigned long N = 4; const string TAG = "q\"uote"; const double UNUSED = 1.5; };
module b {
  typedef sequence<float, a::N> Floats;
  enum E { @value(2) X, Y };
  struct S { Floats f; string<a::N> s; double m[a::N][2]; E e; };
};
)");
  const std::string s = r.omgidl_schema("b::S");
  EXPECT_NE(s.find("const unsigned long N = 4;"), std::string::npos) << s;
  EXPECT_NE(s.find("typedef sequence<float, a::N> Floats;"), std::string::npos) << s;
  EXPECT_NE(s.find("double m[a::N][2];"), std::string::npos) << s;
  EXPECT_NE(s.find("@value(2) X"), std::string::npos) << s;
  EXPECT_EQ(s.find("UNUSED"), std::string::npos) << s;
  EXPECT_EQ(s.find("TAG"), std::string::npos) << s;
  idl::TypeRegistry again = registry_of(s);
  expect_equivalent(again.get_struct("b::S"), r.get_struct("b::S"));
  EXPECT_TRUE(again.get("a::N").value == r.get("a::N").value);
}

}  // namespace
