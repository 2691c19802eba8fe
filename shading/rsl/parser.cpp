#include "shading/rsl/parser.h"

#include <algorithm>
#include <map>

#include "shading/rsl/lexer.h"

namespace penumbra::rsl {

namespace {

const std::map<std::string, Base> kTypeNames = {{"float", Base::Float},   {"color", Base::Color},
                                                {"point", Base::Point},   {"vector", Base::Vector},
                                                {"normal", Base::Normal}, {"matrix", Base::Matrix},
                                                {"string", Base::String}, {"void", Base::Void}};

const std::map<std::string, ShaderKind> kShaderKinds = {
    {"surface", ShaderKind::Surface},
    {"light", ShaderKind::Light},
    {"displacement", ShaderKind::Displacement},
    {"volume", ShaderKind::Volume},
    {"imager", ShaderKind::Imager},
    {"transformation", ShaderKind::Displacement}};

// RSL 2.0 words this implementation leaves out: a clear error rather than a puzzling one.
const char *const kRsl2Words[] = {"class",  "public", "private", "shader", "method",
                                  "resize", "push",   "pop",     "gather", "struct"};

// Hostile sources end in an error, not a stack overflow: nesting (parentheses, blocks, unary
// operators, ?:) and the depth of an expression tree (a sum of many terms) are bounded.
constexpr int kMaxNesting = 256;
constexpr int kMaxDepth = 512;
constexpr int kMaxArray = 4096;  // elements: a register holds that many for every point

class Parser {
  public:
    Parser(std::vector<Token> tokens) : t_(std::move(tokens)) {}

    TranslationUnit unit() {
        TranslationUnit out;
        while (peek().kind != Tok::End) out.definitions.push_back(definition());
        return out;
    }

  private:
    std::vector<Token> t_;
    size_t at_ = 0;
    int nesting_ = 0;

    struct Nested {
        Parser &p;
        explicit Nested(Parser &parser) : p(parser) {
            if (++p.nesting_ > kMaxNesting)
                throw CompileError(p.peek().pos,
                                   "nested more than " + std::to_string(kMaxNesting) + " deep");
        }
        ~Nested() { --p.nesting_; }
    };
    // A node whose kids are built: its depth, bounded.
    void sized(Expr &e) const {
        for (const ExprPtr &k : e.kids) e.depth = std::max(e.depth, k->depth + 1);
        if (e.depth > kMaxDepth)
            throw CompileError(
                e.pos, "an expression more than " + std::to_string(kMaxDepth) + " operators deep");
    }

    const Token &peek(int k = 0) const { return t_[std::min(at_ + k, t_.size() - 1)]; }
    const Token &next() { return t_[at_ < t_.size() - 1 ? at_++ : at_]; }
    bool isPunct(const char *p, int k = 0) const {
        return peek(k).kind == Tok::Punct && peek(k).text == p;
    }
    bool isWord(const char *w, int k = 0) const {
        return peek(k).kind == Tok::Ident && peek(k).text == w;
    }
    bool accept(const char *p) {
        if (!isPunct(p)) return false;
        next();
        return true;
    }
    [[noreturn]] void fail(const std::string &what) const {
        const Token &tok = peek();
        std::string found = tok.kind == Tok::End      ? "end of file"
                            : tok.kind == Tok::String ? "\"" + tok.text + "\""
                                                      : "'" + tok.text + "'";
        throw CompileError(tok.pos, "syntax error: expected " + what + ", found " + found);
    }
    void expect(const char *p) {
        if (!accept(p)) fail(std::string("'") + p + "'");
    }
    std::string ident(const char *what) {
        if (peek().kind != Tok::Ident) fail(what);
        return next().text;
    }
    bool isTypeWord(int k = 0) const {
        return peek(k).kind == Tok::Ident && kTypeNames.count(peek(k).text);
    }
    bool isQualifier(int k = 0) const {
        return isWord("uniform", k) || isWord("varying", k) || isWord("output", k) ||
               isWord("extern", k);
    }
    void rejectRsl2() const {
        if (peek().kind != Tok::Ident) return;
        for (const char *w : kRsl2Words)
            if (peek().text == w && (w != std::string("shader") || peek(1).kind == Tok::Ident))
                throw CompileError(peek().pos, "'" + peek().text +
                                                   "': RSL 2.0 classes and co-shaders are not "
                                                   "supported");
    }

    // [output] [extern] [uniform|varying] type
    VarDef qualifiedType() {
        VarDef v;
        v.pos = peek().pos;
        for (bool more = true; more;) {
            more = true;
            if (isWord("output"))
                next(), v.output = true;
            else if (isWord("extern"))
                next(), v.isExtern = true;
            else if (isWord("uniform"))
                next(), v.type.storage = Storage::Uniform;
            else if (isWord("varying"))
                next(), v.type.storage = Storage::Varying;
            else
                more = false;
        }
        if (!isTypeWord()) fail("a type");
        v.type.base = kTypeNames.at(next().text);
        return v;
    }

    // name [ '[' N ']' ] [= init]
    void declarator(VarDef &v, bool allowUnsized) {
        v.pos = peek().pos;
        v.name = ident("a variable name");
        if (accept("[")) {
            if (allowUnsized && accept("]")) {
                v.type.arraySize = -1;
            } else {
                if (peek().kind != Tok::Number || peek().number < 1)
                    fail("an array length (a positive number)");
                if (peek().number > kMaxArray)
                    throw CompileError(peek().pos, "an array longer than " +
                                                       std::to_string(kMaxArray) + " elements");
                v.type.arraySize = int(next().number);
                expect("]");
            }
        }
        if (accept("=")) v.init = assignment();
    }

    // Formal parameters: declarations separated by ';' (shaders) or ';' and ',' (functions).
    std::vector<VarDef> formals(bool function) {
        std::vector<VarDef> out;
        expect("(");
        while (!isPunct(")")) {
            VarDef base = qualifiedType();
            for (;;) {
                VarDef v;
                v.type = base.type, v.output = base.output, v.isExtern = base.isExtern;
                declarator(v, function);
                out.push_back(std::move(v));
                if (!isPunct(",")) break;
                next();
                if (isTypeWord() || isQualifier()) {  // "float a, float b": C style
                    --at_;
                    break;
                }
            }
            if (accept(";") || accept(",")) continue;
            if (!isPunct(")")) fail("';' or ')'");
        }
        expect(")");
        return out;
    }

    std::unique_ptr<FunctionDef> definition() {
        rejectRsl2();
        auto f = std::make_unique<FunctionDef>();
        f->pos = peek().pos;
        if (peek().kind == Tok::Ident && kShaderKinds.count(peek().text) &&
            peek(1).kind == Tok::Ident && peek(2).kind == Tok::Punct && peek(2).text == "(") {
            f->kind = kShaderKinds.at(next().text);
        } else if (isTypeWord() && peek(1).kind == Tok::Ident) {
            f->returnType.base = kTypeNames.at(next().text);
        } else if (peek().kind == Tok::Ident && peek(1).kind == Tok::Punct && peek(1).text == "(") {
            f->returnType = Type::voidType();  // an old-style function without a type
        } else {
            fail("a shader or function definition");
        }
        f->pos = peek().pos;
        f->name = ident("a name");
        f->params = formals(f->kind == ShaderKind::Function);
        if (!isPunct("{")) fail("'{'");
        f->body = block();
        return f;
    }

    StmtPtr makeStmt(StmtKind k) {
        auto s = std::make_unique<Stmt>();
        s->kind = k;
        s->pos = peek().pos;
        return s;
    }

    StmtPtr block() {
        StmtPtr s = makeStmt(StmtKind::Block);
        expect("{");
        while (!isPunct("}")) {
            if (peek().kind == Tok::End) fail("'}'");
            s->body.push_back(statement());
        }
        expect("}");
        return s;
    }

    StmtPtr declaration() {
        StmtPtr s = makeStmt(StmtKind::Decl);
        VarDef base = qualifiedType();
        // A nested function: type name (
        if (peek().kind == Tok::Ident && isPunct("(", 1) && !base.output) {
            StmtPtr fs = makeStmt(StmtKind::Function);
            fs->function = std::make_unique<FunctionDef>();
            fs->function->pos = peek().pos;
            fs->function->returnType = base.type;
            fs->function->returnType.storage = Storage::Default;
            fs->function->name = next().text;
            fs->function->params = formals(true);
            fs->function->body = block();
            return fs;
        }
        for (;;) {
            VarDef v;
            v.type = base.type, v.output = base.output, v.isExtern = base.isExtern;
            declarator(v, false);
            s->vars.push_back(std::move(v));
            if (!accept(",")) break;
        }
        expect(";");
        return s;
    }

    StmtPtr statement() {
        Nested nested(*this);
        rejectRsl2();
        const Token &tok = peek();
        if (isPunct("{")) return block();
        if (accept(";")) return makeStmt(StmtKind::Block);
        if (isTypeWord() || isQualifier()) {
            // "color (..)" or "point "world" ..." starting an expression statement is not
            // valid RSL either, so a type word always starts a declaration.
            return declaration();
        }
        if (tok.kind == Tok::Ident) {
            if (tok.text == "if") {
                StmtPtr s = makeStmt(StmtKind::If);
                next();
                expect("(");
                s->expr = expression();
                expect(")");
                s->body.push_back(statement());
                if (isWord("else")) {
                    next();
                    s->body.push_back(statement());
                }
                return s;
            }
            if (tok.text == "while") {
                StmtPtr s = makeStmt(StmtKind::While);
                next();
                expect("(");
                s->expr = expression();
                expect(")");
                s->body.push_back(statement());
                return s;
            }
            if (tok.text == "for") {
                StmtPtr s = makeStmt(StmtKind::For);
                next();
                expect("(");
                if (!isPunct(";")) {
                    StmtPtr init = makeStmt(StmtKind::Expr);
                    init->expr = expression();
                    s->init = std::move(init);
                }
                expect(";");
                if (!isPunct(";")) s->expr = expression();
                expect(";");
                if (!isPunct(")")) s->step = expression();
                expect(")");
                s->body.push_back(statement());
                return s;
            }
            if (tok.text == "break" || tok.text == "continue") {
                StmtPtr s = makeStmt(tok.text == "break" ? StmtKind::Break : StmtKind::Continue);
                next();
                if (peek().kind == Tok::Number) {
                    s->levels = int(next().number);
                    if (s->levels < 1) throw CompileError(s->pos, "break/continue level below 1");
                }
                expect(";");
                return s;
            }
            if (tok.text == "return") {
                StmtPtr s = makeStmt(StmtKind::Return);
                next();
                if (!isPunct(";")) s->expr = expression();
                expect(";");
                return s;
            }
            if ((tok.text == "illuminance" || tok.text == "illuminate" || tok.text == "solar") &&
                isPunct("(", 1)) {
                StmtPtr s = makeStmt(tok.text == "illuminance"  ? StmtKind::Illuminance
                                     : tok.text == "illuminate" ? StmtKind::Illuminate
                                                                : StmtKind::Solar);
                next();
                expect("(");
                while (!isPunct(")")) {
                    s->args.push_back(assignment());
                    if (!accept(",")) break;
                }
                expect(")");
                s->body.push_back(statement());
                return s;
            }
        }
        StmtPtr s = makeStmt(StmtKind::Expr);
        s->expr = expression();
        expect(";");
        return s;
    }

    ExprPtr makeExpr(ExprKind k, const SourcePos &pos) {
        auto e = std::make_unique<Expr>();
        e->kind = k;
        e->pos = pos;
        return e;
    }

    ExprPtr expression() { return assignment(); }

    ExprPtr assignment() {
        Nested nested(*this);
        ExprPtr lhs = ternary();
        static const char *ops[] = {"=", "+=", "-=", "*=", "/="};
        for (const char *op : ops)
            if (isPunct(op)) {
                if (lhs->kind != ExprKind::Name && lhs->kind != ExprKind::Index)
                    throw CompileError(
                        peek().pos, "the left side of '" + std::string(op) + "' is not a variable");
                ExprPtr e = makeExpr(ExprKind::Assign, peek().pos);
                next();
                e->op = op;
                e->kids.push_back(std::move(lhs));
                e->kids.push_back(assignment());
                sized(*e);
                return e;
            }
        return lhs;
    }

    ExprPtr ternary() {
        Nested nested(*this);
        ExprPtr c = binary(0);
        if (!isPunct("?")) return c;
        ExprPtr e = makeExpr(ExprKind::Ternary, peek().pos);
        next();
        e->kids.push_back(std::move(c));
        e->kids.push_back(assignment());
        expect(":");
        e->kids.push_back(ternary());
        sized(*e);
        return e;
    }

    // Binary operators by precedence, lowest first.
    ExprPtr binary(int level) {
        static const std::vector<std::vector<const char *>> levels = {
            {"||"},     {"&&"}, {"==", "!="}, {"<", ">", "<=", ">="},
            {"+", "-"}, {"^"},  {"*", "/"},   {"."}};
        if (level == int(levels.size())) return unary();
        ExprPtr lhs = binary(level + 1);
        for (;;) {
            const char *match = nullptr;
            for (const char *op : levels[level])
                if (isPunct(op)) match = op;
            if (!match) return lhs;
            ExprPtr e = makeExpr(ExprKind::Binary, peek().pos);
            next();
            e->op = match;
            e->kids.push_back(std::move(lhs));
            e->kids.push_back(binary(level + 1));
            sized(*e);
            lhs = std::move(e);
        }
    }

    ExprPtr unary() {
        Nested nested(*this);
        if (isPunct("-") || isPunct("!") || isPunct("+")) {
            ExprPtr e = makeExpr(ExprKind::Unary, peek().pos);
            e->op = next().text;
            e->kids.push_back(unary());
            if (e->op == "+") return std::move(e->kids[0]);
            sized(*e);
            return e;
        }
        if (isTypeWord() && peek().text != "void") {
            // A cast: type ["space"] expr; "color (..)" is a cast of a tuple.
            ExprPtr e = makeExpr(ExprKind::Cast, peek().pos);
            e->castType.base = kTypeNames.at(next().text);
            if (peek().kind == Tok::String) {
                e->hasSpace = true;
                e->text = next().text;
            }
            e->kids.push_back(unary());
            sized(*e);
            return e;
        }
        return postfix();
    }

    ExprPtr postfix() {
        ExprPtr e = primary();
        while (isPunct("[")) {
            ExprPtr ix = makeExpr(ExprKind::Index, peek().pos);
            next();
            ix->kids.push_back(std::move(e));
            ix->kids.push_back(expression());
            expect("]");
            sized(*ix);
            e = std::move(ix);
        }
        return e;
    }

    ExprPtr primary() {
        const Token &tok = peek();
        if (tok.kind == Tok::Number) {
            ExprPtr e = makeExpr(ExprKind::Number, tok.pos);
            e->number = next().number;
            return e;
        }
        if (tok.kind == Tok::String) {
            ExprPtr e = makeExpr(ExprKind::String, tok.pos);
            e->text = next().text;
            return e;
        }
        if (tok.kind == Tok::Ident) {
            ExprPtr e = makeExpr(ExprKind::Name, tok.pos);
            e->text = next().text;
            if (isPunct("(")) {
                e->kind = ExprKind::Call;
                next();
                while (!isPunct(")")) {
                    e->kids.push_back(assignment());
                    if (!accept(",")) break;
                }
                expect(")");
                sized(*e);
            }
            return e;
        }
        if (isPunct("(")) {
            ExprPtr e = makeExpr(ExprKind::Tuple, tok.pos);
            next();
            e->kids.push_back(expression());
            while (accept(",")) e->kids.push_back(expression());
            expect(")");
            if (e->kids.size() == 1) return std::move(e->kids[0]);
            sized(*e);
            if (e->kids.size() != 3 && e->kids.size() != 16)
                throw CompileError(
                    e->pos, "a tuple has 3 or 16 members, not " + std::to_string(e->kids.size()));
            return e;
        }
        if (isPunct("{")) {
            ExprPtr e = makeExpr(ExprKind::ArrayInit, tok.pos);
            next();
            while (!isPunct("}")) {
                e->kids.push_back(assignment());
                if (!accept(",")) break;
            }
            expect("}");
            sized(*e);
            return e;
        }
        fail("an expression");
    }
};

}  // namespace

const char *shaderKindName(ShaderKind k) {
    switch (k) {
        case ShaderKind::Surface:
            return "surface";
        case ShaderKind::Light:
            return "light";
        case ShaderKind::Displacement:
            return "displacement";
        case ShaderKind::Volume:
            return "volume";
        case ShaderKind::Imager:
            return "imager";
        case ShaderKind::Function:
            return "function";
    }
    return "?";
}

TranslationUnit parse(const std::string &source, const std::string &file) {
    return Parser(tokenize(source, file)).unit();
}

}  // namespace penumbra::rsl
