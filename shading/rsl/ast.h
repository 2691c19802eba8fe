// The syntax tree of a shading-language source file, as the parser builds it and the compiler
// reads it: definitions (shaders and functions), statements and expressions.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "shading/rsl/type.h"

namespace penumbra::rsl {

// Where a construct starts in the (preprocessed) source: its file, line and column.
struct SourcePos {
    std::string file;
    int line = 0, column = 0;
};

struct Expr;
struct Stmt;
using ExprPtr = std::unique_ptr<Expr>;
using StmtPtr = std::unique_ptr<Stmt>;

enum class ExprKind {
    Number,    // number
    String,    // text
    Name,      // text
    Unary,     // op kids[0]
    Binary,    // kids[0] op kids[1]
    Assign,    // kids[0] op= kids[1] (op '=' for plain assignment)
    Ternary,   // kids[0] ? kids[1] : kids[2]
    Call,      // text(kids...)
    Cast,      // castType [space] kids[0]
    Tuple,     // (kids...): a triple or a matrix's 16 numbers
    Index,     // kids[0][kids[1]]
    ArrayInit  // {kids...}
};

struct Expr {
    ExprKind kind;
    SourcePos pos;
    std::string text;  // names, strings, call names, cast spaces
    double number = 0;
    std::string op;  // operator spelling
    std::vector<ExprPtr> kids;
    Type castType;  // Cast: the target type
    bool hasSpace = false;
    int depth = 1;  // of the tree below (the parser bounds it: the compiler recurses as deep)
};

struct VarDef {
    SourcePos pos;
    std::string name;
    Type type;  // storage as written (Storage::Default when unqualified)
    bool output = false;
    bool isExtern = false;
    ExprPtr init;  // may be null
};

struct FunctionDef;

enum class StmtKind {
    Expr,
    Decl,
    Block,
    If,
    While,
    For,
    Break,
    Continue,
    Return,
    Illuminance,
    Illuminate,
    Solar,
    Function
};

struct Stmt {
    StmtKind kind;
    SourcePos pos;
    ExprPtr expr;               // Expr, If/While/For condition, Return value
    std::vector<VarDef> vars;   // Decl
    std::vector<StmtPtr> body;  // Block; If: then [, else]; loops: body; For: init, step
    std::vector<ExprPtr> args;  // illuminance/illuminate/solar arguments
    int levels = 1;             // break/continue N
    std::unique_ptr<FunctionDef> function;  // a nested function definition
    ExprPtr step;                           // For
    StmtPtr init;                           // For
};

enum class ShaderKind { Surface, Light, Displacement, Volume, Imager, Function };
const char *shaderKindName(ShaderKind k);

struct FunctionDef {
    SourcePos pos;
    ShaderKind kind = ShaderKind::Function;
    std::string name;
    Type returnType = Type::voidType();
    std::vector<VarDef> params;
    StmtPtr body;  // a Block
};

struct TranslationUnit {
    std::vector<std::unique_ptr<FunctionDef>> definitions;  // functions and shaders in order
};

}  // namespace penumbra::rsl
