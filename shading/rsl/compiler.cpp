#include "shading/rsl/compiler.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>

#include "shading/rsl/builtins.h"
#include "shading/rsl/lexer.h"
#include "shading/rsl/ops.h"

namespace penumbra::rsl {

namespace {

// What the repeated passes learn about storage: declarations that must be varying, and loops
// and functions that lanes may leave early (their bodies then run under a varying mask).
struct Inference {
    std::set<const void *> varying;
    std::set<const void *> varyingExit;
    bool changed = false;
    void mark(std::set<const void *> &s, const void *key) {
        if (key && s.insert(key).second) changed = true;
    }
};

struct Value {
    int reg = -1;
    Type type;
    bool varying = false;
};

struct Symbol {
    int reg = -1;
    Type type;
    const void *decl = nullptr;  // the declaration, for storage inference (null: fixed)
    bool fixedUniform = false;   // declared uniform: a varying value is an error
    bool global = false;
    std::string name;
};

struct Scope {
    std::map<std::string, Symbol> vars;
    std::multimap<std::string, const FunctionDef *> functions;
    bool barrier = false;  // a function's own scope: outer variables need `extern`
    std::set<std::string> externs;
};

struct GlobalInfo {
    const char *name;
    Base base;
    bool varying;
};

// The globals shaders see (RI 3.2 chapter 12), all in the shading (world) space; Ps (the
// surface point a light shines on) only in light shaders.
// The batch's input a global is bound to (P and Ps are the point shaded; Oi starts as Os).
GlobalInput globalInput(const std::string &n) {
    using G = GlobalInput;
    static const std::map<std::string, G> inputs = {
        {"P", G::P},        {"Ps", G::P},      {"N", G::N},         {"Ng", G::Ng},
        {"I", G::I},        {"dPdu", G::dPdu}, {"dPdv", G::dPdv},   {"Cs", G::Cs},
        {"Os", G::Os},      {"Oi", G::Os},     {"u", G::u},         {"v", G::v},
        {"s", G::s},        {"t", G::t},       {"du", G::du},       {"dv", G::dv},
        {"E", G::E},        {"time", G::time}, {"dtime", G::dtime}, {"ncomps", G::ncomps},
        {"alpha", G::alpha}};
    auto it = inputs.find(n);
    return it == inputs.end() ? G::None : it->second;
}

const GlobalInfo *findGlobalInfo(const std::string &name, ShaderKind k) {
    static const GlobalInfo table[] = {
        {"P", Base::Point, true},        {"N", Base::Normal, true},
        {"Ng", Base::Normal, true},      {"dPdu", Base::Vector, true},
        {"dPdv", Base::Vector, true},    {"u", Base::Float, true},
        {"v", Base::Float, true},        {"du", Base::Float, true},
        {"dv", Base::Float, true},       {"s", Base::Float, true},
        {"t", Base::Float, true},        {"I", Base::Vector, true},
        {"E", Base::Point, false},       {"Cs", Base::Color, true},
        {"Os", Base::Color, true},       {"Ci", Base::Color, true},
        {"Oi", Base::Color, true},       {"L", Base::Vector, true},
        {"Cl", Base::Color, true},       {"Ol", Base::Color, true},
        {"time", Base::Float, true},     {"dtime", Base::Float, false},
        {"dPdtime", Base::Vector, true}, {"ncomps", Base::Float, false},
        {"alpha", Base::Float, true},    {"Ps", Base::Point, true}};
    for (const GlobalInfo &g : table)
        if (name == g.name) return name != "Ps" || k == ShaderKind::Light ? &g : nullptr;
    return nullptr;
}

bool returnsSomewhere(const Stmt &s) {
    if (s.kind == StmtKind::Return) return true;
    if (s.kind == StmtKind::Function) return false;
    for (const StmtPtr &b : s.body)
        if (b && returnsSomewhere(*b)) return true;
    return false;
}

bool assignsName(const Expr &e, const std::string &name) {
    if (e.kind == ExprKind::Assign) {
        const Expr *l = e.kids[0].get();
        while (l->kind == ExprKind::Index) l = l->kids[0].get();
        if (l->kind == ExprKind::Name && l->text == name) return true;
    }
    if (e.kind == ExprKind::Call)  // passed on as an output argument, perhaps
        for (const ExprPtr &k : e.kids)
            if (k->kind == ExprKind::Name && k->text == name) return true;
    for (const ExprPtr &k : e.kids)
        if (k && assignsName(*k, name)) return true;
    return false;
}

bool assignsName(const Stmt &s, const std::string &name) {
    if (s.expr && assignsName(*s.expr, name)) return true;
    if (s.step && assignsName(*s.step, name)) return true;
    if (s.init && assignsName(*s.init, name)) return true;
    for (const VarDef &v : s.vars)
        if (v.init && assignsName(*v.init, name)) return true;
    for (const ExprPtr &a : s.args)
        if (a && assignsName(*a, name)) return true;
    for (const StmtPtr &b : s.body)
        if (b && assignsName(*b, name)) return true;
    return false;
}

class Compiler {
  public:
    Compiler(const TranslationUnit &unit, const FunctionDef &shader, const CompileOptions &opts,
             Inference &inf)
        : unit_(unit), shader_(shader), opts_(opts), inf_(inf) {}

    std::shared_ptr<Program> run() {
        prog_ = std::make_shared<Program>();
        prog_->kind = shader_.kind;
        prog_->name = shader_.name;
        prog_->pos = shader_.pos;
        scopes_.emplace_back();
        for (const auto &def : unit_.definitions)
            if (def->kind == ShaderKind::Function)
                scopes_.back().functions.emplace(def->name, def.get());
        // Parameters: uniform unless declared varying, bound varying, or assigned varying.
        scopes_.emplace_back();
        for (const VarDef &p : shader_.params) {
            if (p.type.arraySize < 0)
                throw CompileError(p.pos, "a shader parameter needs a length");
            bool varying = p.type.storage == Storage::Varying ||
                           opts_.varyingParams.count(p.name) ||
                           (p.type.storage == Storage::Default && inf_.varying.count(&p));
            int reg = newReg(p.type, varying, p.name);
            Symbol sym{reg, regType(reg), &p, p.type.storage == Storage::Uniform, false, p.name};
            scopes_.back().vars[p.name] = sym;
            Parameter param{p.name, regType(reg), reg, p.output, {}};
            prog_->regs[size_t(reg)].writtenOnEntry = p.init != nullptr;
            if (p.init) {
                cur_ = &param.init;
                if (p.init->kind == ExprKind::ArrayInit)
                    arrayInit(sym, *p.init);
                else
                    assign(sym, nullptr, exprAs(*p.init, p.type), p.pos);
            }
            if (p.name == "__category" && p.init && p.init->kind == ExprKind::String)
                prog_->category = p.init->text;
            prog_->params.push_back(std::move(param));
        }
        scopes_.emplace_back();
        // The body is a scope of its own, so that `return` leaves it.
        Node scope;
        scope.kind = NodeKind::Scope;
        scope.depth = 0;
        scope.pos = shader_.pos;
        depth_ = 1;
        prog_->loopLevels = 1;
        functions_.push_back({&shader_, -1, 0, 0});
        cur_ = &scope.a;
        int ctx = inf_.varyingExit.count(&shader_) ? 1 : 0;
        varyingCtx_ += ctx;
        statement(*shader_.body);
        varyingCtx_ -= ctx;
        prog_->body.push_back(std::move(scope));
        removeDeadCode();
        shareTemporaries();
        return prog_;
    }

  private:
    struct FunctionCtx {
        const FunctionDef *def;
        int returnReg;
        int scopeLevel;
        size_t loopsAtEntry;
    };
    struct LoopCtx {
        int level;
        const Stmt *stmt;
    };

    const TranslationUnit &unit_;
    const FunctionDef &shader_;
    const CompileOptions &opts_;
    Inference &inf_;
    std::shared_ptr<Program> prog_;
    std::vector<Scope> scopes_;
    std::vector<Node> *cur_ = nullptr;
    int depth_ = 0;
    int varyingCtx_ = 0;
    std::vector<FunctionCtx> functions_;
    std::vector<LoopCtx> loops_;
    std::vector<const FunctionDef *> inlining_;
    std::map<float, int> floatConsts_;
    std::map<std::string, int> stringConsts_;

    // ---- registers ----
    Type regType(int r) const { return prog_->regs[size_t(r)].type; }
    bool isVarying(int r) const { return prog_->regs[size_t(r)].varying; }
    bool isConstant(int r) const { return prog_->regs[size_t(r)].constant; }

    int newReg(Type t, bool varying, const std::string &name = {}) {
        Register r;
        t.storage = varying ? Storage::Varying : Storage::Uniform;
        r.type = t;
        r.varying = varying;
        r.slots = std::max(1, t.slots());
        r.name = name;
        prog_->regs.push_back(std::move(r));
        return int(prog_->regs.size()) - 1;
    }
    Value makeTemp(Base b, bool varying, int arraySize = 0) {
        Type t{b, arraySize};
        int r = newReg(t, varying);
        return Value{r, regType(r), varying};
    }
    Value constFloat(float f) {
        auto it = floatConsts_.find(f);
        if (it != floatConsts_.end()) return {it->second, regType(it->second), false};
        int r = newReg(Type{Base::Float}, false);
        prog_->regs[size_t(r)].constant = true;
        prog_->regs[size_t(r)].init = {f};
        floatConsts_[f] = r;
        return {r, regType(r), false};
    }
    Value constString(const std::string &s) {
        auto it = stringConsts_.find(s);
        if (it != stringConsts_.end()) return {it->second, regType(it->second), false};
        int r = newReg(Type{Base::String}, false);
        prog_->regs[size_t(r)].constant = true;
        prog_->regs[size_t(r)].strings = {s};
        stringConsts_[s] = r;
        return {r, regType(r), false};
    }
    Value valueOf(int reg) const { return {reg, regType(reg), isVarying(reg)}; }

    // ---- emitting ----
    // Appends an operation; a pure one whose arguments are all constants runs now instead.
    void emit(Kernel k, int dst, std::vector<int> args, const SourcePos &pos, bool pure = true,
              int imm = 0, const std::string &text = {}, const Builtin *b = nullptr,
              float fimm = 0) {
        Instr in;
        in.kernel = k, in.dst = dst, in.args = std::move(args), in.pos = pos;
        in.imm = imm, in.text = text, in.builtin = b, in.fimm = fimm;
        bool fold = pure && dst >= 0 && prog_->regs[size_t(dst)].name.empty() &&
                    !prog_->regs[size_t(dst)].constant && !isVarying(dst);
        for (int a : in.args) fold = fold && isConstant(a);
        // (An operation that reads its destination never folds: the rest of it runs later.)
        if (k == ops::componentSet || k == ops::indexSet) fold = false;
        if (fold) {
            foldNow(in);
            return;
        }
        Node n;
        n.kind = NodeKind::Op;
        n.pos = pos;
        n.op = std::move(in);
        cur_->push_back(std::move(n));
    }

    void foldNow(const Instr &in) {
        Exec x;
        x.program = prog_.get();
        x.n = 1;
        x.offset.assign(prog_->regs.size(), 0);
        x.strings.resize(prog_->regs.size());
        std::vector<int> regs = in.args;
        regs.push_back(in.dst);
        size_t total = 0;
        for (int r : regs) {
            x.offset[size_t(r)] = total;
            total += size_t(prog_->regs[size_t(r)].slots);
        }
        x.arena.assign(total, 0.0f);
        for (int r : regs) {
            const Register &reg = prog_->regs[size_t(r)];
            if (reg.type.base == Base::String) {
                x.strings[size_t(r)] = reg.strings;
                x.strings[size_t(r)].resize(size_t(std::max(1, reg.type.arraySize)));
            } else {
                std::copy(reg.init.begin(), reg.init.end(),
                          x.arena.begin() + long(x.offset[size_t(r)]));
            }
        }
        x.mask.setAll(1);
        in.kernel(x, in);
        Register &d = prog_->regs[size_t(in.dst)];
        d.constant = true;
        if (d.type.base == Base::String)
            d.strings = x.strings[size_t(in.dst)];
        else
            d.init.assign(x.arena.begin() + long(x.offset[size_t(in.dst)]),
                          x.arena.begin() + long(x.offset[size_t(in.dst)] + size_t(d.slots)));
    }

    // ---- names ----
    // Innermost first; a function's barrier hides the caller's variables unless the function
    // declared the name extern (in any of its blocks). Scope 0 (globals) is always seen.
    Symbol *lookupVar(const std::string &name) {
        bool crossed = false, isExtern = false;
        for (size_t k = scopes_.size(); k-- > 0;) {
            Scope &s = scopes_[k];
            auto it = s.vars.find(name);
            if (it != s.vars.end() && (!crossed || k == 0)) return &it->second;
            isExtern = isExtern || s.externs.count(name) > 0;
            if (s.barrier && !isExtern) crossed = true;
        }
        return nullptr;
    }

    // A global variable, made on first use (the program binds only the globals it names).
    Symbol *global(const std::string &name) {
        Scope &g = scopes_.front();
        auto it = g.vars.find(name);
        if (it != g.vars.end()) return &it->second;
        const GlobalInfo *info = findGlobalInfo(name, shader_.kind);
        if (!info) return nullptr;
        int reg = newReg(Type{info->base}, info->varying, name);
        prog_->globals.push_back({name, reg, false, globalInput(name)});
        Symbol sym{reg, regType(reg), nullptr, false, true, name};
        return &(g.vars[name] = sym);
    }

    Symbol &resolve(const std::string &name, const SourcePos &pos) {
        if (Symbol *s = lookupVar(name)) return *s;
        if (Symbol *s = global(name)) return *s;
        throw CompileError(pos, "undefined name '" + name + "'");
    }

    void markWritten(const Symbol &s) {
        if (!s.global) return;
        for (GlobalBinding &g : prog_->globals)
            if (g.reg == s.reg) g.written = true;
    }

    // ---- conversions and assignment ----
    // `v` as type `want` (a float widens to a triple or matrix; triples convert freely).
    Value convert(const Value &v, const Type &want, const SourcePos &pos, const char *what) {
        const Type &t = v.type;
        if (want.base == Base::String || t.base == Base::String) {
            if (want.base == t.base && want.arraySize == t.arraySize) return v;
            throw CompileError(pos, std::string(what) + ": cannot use a " + typeName(t) + " as a " +
                                        typeName(want));
        }
        if (want.isArray() || t.isArray()) {
            if (want.base == t.base && (want.arraySize == t.arraySize || want.arraySize < 0))
                return v;
            throw CompileError(pos, std::string(what) + ": cannot use a " + typeName(t) + " as a " +
                                        typeName(want));
        }
        if (want.base == t.base) return v;
        bool ok =
            (t.base == Base::Float && want.base != Base::Void) || (t.isTriple() && want.isTriple());
        if (!ok)
            throw CompileError(pos, std::string(what) + ": cannot use a " + typeName(t) + " as a " +
                                        typeName(want));
        if (t.isTriple() && want.isTriple())  // the same floats under another name: no copy
            return Value{v.reg, Type{want.base}, v.varying};
        Value out = makeTemp(want.base, v.varying);
        if (want.base == Base::Matrix) {
            // A float as a matrix is that float times the identity.
            Value zero = constFloat(0);
            emit(ops::copy, out.reg, {zero.reg}, pos, false);
            for (int d = 0; d < 4; ++d) {
                Value ix = constFloat(float(d * 5));
                emit(ops::componentSet, out.reg, {ix.reg, v.reg}, pos);
            }
            return out;
        }
        emit(ops::copy, out.reg, {v.reg}, pos);
        return out;
    }

    // Storage rules: a varying value, or any value under a varying condition, makes the
    // variable varying; one declared uniform is then an error.
    void checkStorage(Symbol &target, const Value &v, const SourcePos &pos) {
        bool needVarying = v.varying || varyingCtx_ > 0;
        if (!needVarying || isVarying(target.reg)) return;
        if (target.fixedUniform || target.global) {
            if (v.varying)
                throw CompileError(
                    pos, "a varying value assigned to the uniform variable '" + target.name + "'");
            throw CompileError(pos, "the uniform variable '" + target.name +
                                        "' assigned under a varying condition");
        }
        inf_.mark(inf_.varying, target.decl);
    }

    void assign(Symbol &target, const Expr *index, const Value &value, const SourcePos &pos) {
        markWritten(target);
        const Type &tt = target.type;
        if (index) {
            Value ix = expr(*index);
            if (!ix.type.isFloat()) throw CompileError(pos, "an index must be a float");
            Type elem = tt.isArray() ? tt.element() : Type{Base::Float};
            if (!tt.isArray() && !tt.isTriple() && !tt.isMatrix())
                throw CompileError(pos, "'" + target.name + "' is not an array");
            Value v = convert(value, elem, pos, "assignment");
            Value merged{v.reg, v.type, v.varying || ix.varying};
            checkStorage(target, merged, pos);
            if (!isVarying(target.reg) && merged.varying) return;  // next pass makes it varying
            if (tt.isArray())
                emit(ops::indexSet, target.reg, {ix.reg, v.reg}, pos, false, tt.arraySize);
            else
                emit(ops::componentSet, target.reg, {ix.reg, v.reg}, pos, false);
            return;
        }
        Value v = convert(value, tt, pos, "assignment");
        checkStorage(target, v, pos);
        if (tt.base == Base::String) {
            emit(ops::copyString, target.reg, {v.reg}, pos, false);
            return;
        }
        if (!isVarying(target.reg) && v.varying) return;  // the next pass makes it varying
        emit(ops::copy, target.reg, {v.reg}, pos, false);
    }

    // ---- expressions ----
    Value expr(const Expr &e) {
        switch (e.kind) {
            case ExprKind::Number:
                return constFloat(float(e.number));
            case ExprKind::String:
                return constString(e.text);
            case ExprKind::Name: {
                if (e.text == "PI" && !lookupVar("PI")) return constFloat(float(M_PI));
                Symbol &s = resolve(e.text, e.pos);
                return valueOf(s.reg);
            }
            case ExprKind::Unary:
                return unaryExpr(e);
            case ExprKind::Binary:
                return binaryExpr(e);
            case ExprKind::Assign:
                return assignExpr(e);
            case ExprKind::Ternary:
                return ternaryExpr(e);
            case ExprKind::Call:
                return call(e);
            case ExprKind::Cast:
                return castExpr(e);
            case ExprKind::Tuple:
                return tupleExpr(e);
            case ExprKind::Index:
                return indexExpr(e);
            case ExprKind::ArrayInit:
                throw CompileError(e.pos, "an array initialiser {...} belongs in a declaration");
        }
        throw CompileError(e.pos, "unknown expression");
    }

    Value unaryExpr(const Expr &e) {
        Value a = expr(*e.kids[0]);
        if (a.type.isString() || a.type.isArray())
            throw CompileError(e.pos, "'" + e.op + "' does not apply to a " + typeName(a.type));
        if (e.op == "!") {
            Value out = makeTemp(Base::Float, a.varying);
            emit(ops::logicalNot, out.reg, {a.reg}, e.pos);
            return out;
        }
        Value out = makeTemp(a.type.base, a.varying);
        emit(ops::neg, out.reg, {a.reg}, e.pos);
        return out;
    }

    Value binaryExpr(const Expr &e) {
        bool arithmetic = e.op == "+" || e.op == "-" || e.op == "*" || e.op == "/";
        HintGuard g(*this, arithmetic ? hint_ : Type::voidType());
        Value a = expr(*e.kids[0]), b = expr(*e.kids[1]);
        return binaryOp(e.op, a, b, e.pos);
    }

    Value binaryOp(const std::string &op, Value a, Value b, const SourcePos &pos) {
        const bool varying = a.varying || b.varying;
        const Type &ta = a.type, &tb = b.type;
        auto bad = [&]() {
            return CompileError(
                pos, "'" + op + "' does not apply to " + typeName(ta) + " and " + typeName(tb));
        };
        if (ta.isArray() || tb.isArray()) throw bad();
        if (ta.isString() || tb.isString()) {
            if (!(ta.isString() && tb.isString()) || (op != "==" && op != "!=")) throw bad();
            Value out = makeTemp(Base::Float, false);
            emit(op == "==" ? ops::stringEqual : ops::stringNotEqual, out.reg, {a.reg, b.reg}, pos);
            return out;
        }
        if (op == "&&" || op == "||") {
            Value out = makeTemp(Base::Float, varying);
            emit(op == "&&" ? ops::logicalAnd : ops::logicalOr, out.reg, {a.reg, b.reg}, pos);
            return out;
        }
        if (op == "==" || op == "!=") {
            Value out = makeTemp(Base::Float, varying);
            emit(op == "==" ? ops::equal : ops::notEqual, out.reg, {a.reg, b.reg}, pos);
            return out;
        }
        if (op == "<" || op == ">" || op == "<=" || op == ">=") {
            if (!ta.isFloat() || !tb.isFloat()) throw bad();
            Kernel k = op == "<"    ? ops::less
                       : op == ">"  ? ops::greater
                       : op == "<=" ? ops::lessEqual
                                    : ops::greaterEqual;
            Value out = makeTemp(Base::Float, varying);
            emit(k, out.reg, {a.reg, b.reg}, pos);
            return out;
        }
        if (op == ".") {
            if (!ta.isTriple() || !tb.isTriple()) throw bad();
            Value out = makeTemp(Base::Float, varying);
            emit(ops::dot, out.reg, {a.reg, b.reg}, pos);
            return out;
        }
        if (op == "^") {
            if (!ta.isTriple() || !tb.isTriple()) throw bad();
            Value out = makeTemp(ta.base == Base::Color ? Base::Color : Base::Vector, varying);
            emit(ops::cross, out.reg, {a.reg, b.reg}, pos);
            return out;
        }
        // + - * /
        if (ta.isMatrix() || tb.isMatrix()) {
            if (ta.isTriple() || tb.isTriple()) throw bad();
            Value out = makeTemp(Base::Matrix, varying);
            if (ta.isMatrix() && tb.isMatrix() && (op == "*" || op == "/")) {
                emit(op == "*" ? ops::matrixMultiply : ops::matrixDivide, out.reg, {a.reg, b.reg},
                     pos);
                return out;
            }
            if ((op == "+" || op == "-") && !(ta.isMatrix() && tb.isMatrix())) throw bad();
            if (op == "/" && !tb.isFloat()) throw bad();
            Kernel k = op == "+"   ? ops::add
                       : op == "-" ? ops::sub
                       : op == "*" ? ops::mul
                                   : ops::div;
            emit(k, out.reg, {a.reg, b.reg}, pos);
            return out;
        }
        Base base = ta.isTriple() ? ta.base : tb.base;
        if (ta.isTriple() && tb.isTriple() && ta.base != tb.base) {
            // point - point is a vector; a colour never mixes with a geometric triple silently.
            if ((ta.base == Base::Color) != (tb.base == Base::Color)) throw bad();
            base = ta.base == Base::Point && tb.base == Base::Point ? Base::Vector : ta.base;
        }
        Value out = makeTemp(base, varying);
        Kernel k = op == "+" ? ops::add : op == "-" ? ops::sub : op == "*" ? ops::mul : ops::div;
        emit(k, out.reg, {a.reg, b.reg}, pos);
        return out;
    }

    Value assignExpr(const Expr &e) {
        const Expr *lhs = e.kids[0].get();
        const Expr *index = nullptr;
        if (lhs->kind == ExprKind::Index) {
            index = lhs->kids[1].get();
            lhs = lhs->kids[0].get();
            if (lhs->kind != ExprKind::Name)
                throw CompileError(e.pos, "the left side of an assignment is not a variable");
        }
        Symbol &target = resolve(lhs->text, lhs->pos);
        Value rhs;
        if (e.kids[1]->kind == ExprKind::ArrayInit) {
            if (e.op != "=" || index) throw CompileError(e.pos, "an array initialiser needs '='");
            arrayInit(target, *e.kids[1]);
            return valueOf(target.reg);
        }
        rhs = exprAs(*e.kids[1], index ? target.type.element() : target.type);
        if (e.op != "=") {
            Value current = index ? indexExpr(*e.kids[0]) : valueOf(target.reg);
            rhs = binaryOp(e.op.substr(0, 1), current, rhs, e.pos);
        }
        assign(target, index, rhs, e.pos);
        return valueOf(target.reg);
    }

    void arrayInit(Symbol &target, const Expr &init) {
        if (!target.type.isArray())
            throw CompileError(init.pos, "'" + target.name + "' is not an array");
        if (int(init.kids.size()) > target.type.arraySize)
            throw CompileError(init.pos, "too many values for '" + target.name + "' (" +
                                             std::to_string(target.type.arraySize) + ")");
        for (size_t k = 0; k < init.kids.size(); ++k) {
            Value v = expr(*init.kids[k]);
            Expr ix;
            ix.kind = ExprKind::Number;
            ix.number = double(k);
            ix.pos = init.pos;
            if (target.type.base == Base::String) {
                v = convert(v, target.type.element(), init.pos, "array value");
                emit(ops::stringIndexSet, target.reg, {constFloat(float(k)).reg, v.reg}, init.pos,
                     false, target.type.arraySize);
                markWritten(target);
                continue;
            }
            assign(target, &ix, v, init.pos);
        }
    }

    Value ternaryExpr(const Expr &e) {
        Value c = exprAs(*e.kids[0], Type::voidType());
        if (!c.type.isFloat()) throw CompileError(e.pos, "the condition of '?:' must be a float");
        Value a = expr(*e.kids[1]), b = expr(*e.kids[2]);
        Type t = a.type;
        if (a.type.isFloat() && !b.type.isFloat()) t = b.type;
        a = convert(a, t, e.pos, "'?:'");
        b = convert(b, t, e.pos, "'?:'");
        bool varying = c.varying || a.varying || b.varying;
        if (t.base == Base::String) {
            if (c.varying) throw CompileError(e.pos, "a varying choice between strings");
            int r = newReg(t, false);
            emit(ops::selectString, r, {c.reg, a.reg, b.reg}, e.pos);
            return valueOf(r);
        }
        int r = newReg(t, varying);
        emit(ops::select, r, {c.reg, a.reg, b.reg}, e.pos);
        return valueOf(r);
    }

    Value tupleExpr(const Expr &e) {
        std::vector<Value> parts;
        bool varying = false;
        for (const ExprPtr &k : e.kids) {
            Value v = expr(*k);
            if (!v.type.isFloat()) throw CompileError(k->pos, "a tuple's members must be floats");
            varying = varying || v.varying;
            parts.push_back(v);
        }
        Value out = makeTemp(parts.size() == 16 ? Base::Matrix : Base::Point, varying);
        bool constant = true;
        for (const Value &v : parts) constant = constant && isConstant(v.reg);
        if (constant) {  // a literal: its value is the register's
            Register &r = prog_->regs[size_t(out.reg)];
            r.constant = true;
            for (const Value &v : parts) r.init.push_back(prog_->regs[size_t(v.reg)].init[0]);
            return out;
        }
        // componentSet reads its destination: never folded one component at a time.
        for (size_t k = 0; k < parts.size(); ++k)
            emit(ops::componentSet, out.reg, {constFloat(float(k)).reg, parts[k].reg}, e.pos,
                 false);
        return out;
    }

    Value indexExpr(const Expr &e) {
        Value a = expr(*e.kids[0]);
        Value ix = expr(*e.kids[1]);
        if (!ix.type.isFloat()) throw CompileError(e.pos, "an index must be a float");
        bool varying = a.varying || ix.varying;
        if (a.type.isArray()) {
            Type el = a.type.element();
            int r = newReg(el, varying && el.base != Base::String);
            if (el.base == Base::String) {
                if (ix.varying) throw CompileError(e.pos, "a varying index into a string array");
                emit(ops::stringIndexGet, r, {a.reg, ix.reg}, e.pos, true, a.type.arraySize);
            } else {
                emit(ops::indexGet, r, {a.reg, ix.reg}, e.pos, true, a.type.arraySize);
            }
            return valueOf(r);
        }
        if (a.type.isTriple() || a.type.isMatrix()) {
            Value out = makeTemp(Base::Float, varying);
            emit(ops::componentGet, out.reg, {a.reg, ix.reg}, e.pos);
            return out;
        }
        throw CompileError(e.pos, "a " + typeName(a.type) + " cannot be indexed");
    }

    Value castExpr(const Expr &e) {
        const Type want = e.castType;
        Value v = exprAs(*e.kids[0], Type{want.base});
        if (want.base == Base::String || want.base == Base::Void)
            throw CompileError(e.pos, "no cast to " + std::string(baseName(want.base)));
        if (v.type.isString() || v.type.isArray())
            throw CompileError(e.pos,
                               "cannot cast a " + typeName(v.type) + " to " + baseName(want.base));
        if (want.base == Base::Float) {
            if (!v.type.isFloat())
                throw CompileError(e.pos, "cannot cast a " + typeName(v.type) + " to float");
            return v;
        }
        Value out = convert(v, Type{want.base}, e.pos, "cast");
        if (!e.hasSpace) return out;
        Value r = makeTemp(want.base, out.varying);
        if (want.base == Base::Color) {
            if (!isColorSpace(e.text))
                throw CompileError(e.pos, "unknown colour space \"" + e.text + "\"");
            emit(castColor, r.reg, {out.reg}, e.pos, true, 0, e.text);
            return r;
        }
        prog_->usesSpaces = true;
        if (want.base == Base::Matrix) {
            emit(castMatrix, r.reg, {out.reg}, e.pos, false, 0, e.text);
            return r;
        }
        int kind = want.base == Base::Point ? 0 : want.base == Base::Vector ? 1 : 2;
        emit(castPoint, r.reg, {out.reg}, e.pos, false, kind, e.text);
        return r;
    }

    // ---- calls ----
    Value call(const Expr &e) {
        // User functions first (innermost scope first), by argument count.
        for (size_t k = scopes_.size(); k-- > 0;) {
            auto range = scopes_[k].functions.equal_range(e.text);
            for (auto it = range.first; it != range.second; ++it)
                if (it->second->params.size() == e.kids.size()) return callUser(*it->second, e);
        }
        return callBuiltin(e);
    }

    Value callUser(const FunctionDef &f, const Expr &e) {
        if (std::find(inlining_.begin(), inlining_.end(), &f) != inlining_.end())
            throw CompileError(e.pos, "recursion: '" + f.name +
                                          "' calls itself (RSL has no "
                                          "recursion)");
        if (f.returnType.base != Base::Void && !returnsSomewhere(*f.body))
            throw CompileError(f.pos, "missing return in '" + f.name + "', which returns " +
                                          typeName(f.returnType));
        // Arguments are evaluated in the caller's scope.
        std::vector<Value> args;
        std::vector<Symbol *> outs;
        for (size_t k = 0; k < f.params.size(); ++k) {
            const VarDef &p = f.params[k];
            const Expr &a = *e.kids[k];
            if (p.output) {
                if (a.kind != ExprKind::Name)
                    throw CompileError(a.pos, "argument " + std::to_string(k + 1) + " of '" +
                                                  f.name + "' is an output: it must be a variable");
                Symbol &s = resolve(a.text, a.pos);
                if (!s.type.sameShape(p.type) && !(s.type.isTriple() && p.type.isTriple()) &&
                    !(p.type.arraySize < 0 && s.type.base == p.type.base))
                    throw CompileError(a.pos, "argument " + std::to_string(k + 1) + " of '" +
                                                  f.name + "': a " + typeName(s.type) +
                                                  " where a " + typeName(p.type) + " is wanted");
                outs.push_back(&s);
                args.push_back(valueOf(s.reg));
            } else {
                outs.push_back(nullptr);
                Value v = exprAs(a, p.type);
                Type want = p.type;
                if (want.arraySize < 0) want.arraySize = v.type.arraySize;
                args.push_back(convert(
                    v, want, a.pos,
                    ("argument " + std::to_string(k + 1) + " of '" + f.name + "'").c_str()));
            }
        }
        inlining_.push_back(&f);
        Scope scope;
        scope.barrier = true;
        scopes_.push_back(std::move(scope));
        for (size_t k = 0; k < f.params.size(); ++k) {
            const VarDef &p = f.params[k];
            Type pt = p.type;
            if (pt.arraySize < 0) pt.arraySize = args[k].type.arraySize;
            if (outs[k]) {
                Symbol alias = *outs[k];
                alias.name = p.name;
                scopes_.back().vars[p.name] = alias;
                continue;
            }
            bool written = assignsName(*f.body, p.name);
            if (!written) {
                Symbol s{args[k].reg, regType(args[k].reg), nullptr, false, false, p.name};
                s.type.base = pt.base;  // a point passed as a vector reads as one
                scopes_.back().vars[p.name] = s;
                continue;
            }
            bool varying =
                args[k].varying || p.type.storage == Storage::Varying || inf_.varying.count(&p);
            int reg = newReg(pt, varying, p.name);
            Symbol s{reg, regType(reg), &p, p.type.storage == Storage::Uniform, false, p.name};
            scopes_.back().vars[p.name] = s;
            assign(scopes_.back().vars[p.name], nullptr, args[k], e.pos);
        }
        int ret = -1;
        if (f.returnType.base != Base::Void)
            ret = newReg(f.returnType, inf_.varying.count(&f) > 0, "");
        Node node;
        node.kind = NodeKind::Scope;
        node.depth = depth_;
        node.pos = e.pos;
        std::vector<Node> *outer = cur_;
        cur_ = &node.a;
        functions_.push_back({&f, ret, depth_, loops_.size()});
        ++depth_;
        prog_->loopLevels = std::max(prog_->loopLevels, depth_);
        int ctx = inf_.varyingExit.count(&f) ? 1 : 0;
        varyingCtx_ += ctx;
        for (const StmtPtr &s : f.body->body) statement(*s);
        varyingCtx_ -= ctx;
        --depth_;
        functions_.pop_back();
        cur_ = outer;
        scopes_.pop_back();
        inlining_.pop_back();
        if (returnsSomewhere(*f.body))
            cur_->push_back(std::move(node));
        else
            for (Node &n : node.a) cur_->push_back(std::move(n));
        if (ret < 0) return Value{-1, Type::voidType(), false};
        return valueOf(ret);
    }

    // How well an argument of type t fits signature code c: 0 exact, 1 by conversion, -1 not.
    static int fit(char c, const Type &t) {
        if (c == 'A')
            return t.isArray() && (t.base == Base::Float || t.element().isTriple()) ? 0 : -1;
        if (c == 'a') return 0;  // a query's answer: any type, arrays too (option "Format")
        if (t.isArray()) return -1;
        switch (c) {
            case 'f':
                return t.isFloat() ? 0 : -1;
            case 's':
                return t.isString() ? 0 : -1;
            case 'm':
                return t.isMatrix() ? 0 : t.isFloat() ? 2 : -1;
            case 'c':
                return t.base == Base::Color ? 0 : t.isFloat() ? 2 : -1;
            case 'p':
            case 'v':
            case 'n': {
                Base want = c == 'p' ? Base::Point : c == 'v' ? Base::Vector : Base::Normal;
                return t.base == want ? 0 : t.isPointLike() ? 1 : t.isFloat() ? 2 : -1;
            }
            case 't':
                return t.isPointLike() ? 0 : -1;
            case 'T':
                return t.isTriple() ? 0 : -1;
            case 'g':
                return t.isFloat() || t.isTriple() ? 0 : -1;
            case 'a':
                return 0;
        }
        return -1;
    }

    static Type codeType(char c) {
        switch (c) {
            case 'f':
                return {Base::Float};
            case 's':
                return {Base::String};
            case 'm':
                return {Base::Matrix};
            case 'c':
                return {Base::Color};
            case 'p':
                return {Base::Point};
            case 'v':
                return {Base::Vector};
            case 'n':
                return {Base::Normal};
        }
        return Type::voidType();
    }

    struct Signature {
        std::vector<char> code;
        std::vector<bool> output;
        bool more = false;  // '.': any number of any type after the fixed ones
    };
    static Signature signature(const char *p) {
        Signature s;
        for (bool out = false; *p; ++p) {
            if (*p == '&') {
                out = true;
                continue;
            }
            if (*p == '.') {
                s.more = true;
                break;
            }
            s.code.push_back(*p);
            s.output.push_back(out);
            out = false;
        }
        return s;
    }

    // The type a context asks of a call whose result type is the context's (texture, noise).
    Type hint_ = Type::voidType();
    struct HintGuard {
        Compiler &c;
        Type saved;
        HintGuard(Compiler &c, Type t) : c(c), saved(c.hint_) { c.hint_ = t; }
        ~HintGuard() { c.hint_ = saved; }
    };
    Value exprAs(const Expr &e, Type hint) {
        HintGuard g(*this, hint);
        return expr(e);
    }

    Value callBuiltin(const Expr &e) {
        const auto &table = builtinTable();
        const Type hint = hint_;
        HintGuard none(*this, Type::voidType());
        std::vector<Value> args;
        // texture("name"[channel], ...): the channel becomes a trailing "channel" pair.
        int channel = -1;
        for (size_t k = 0; k < e.kids.size(); ++k) {
            const Expr &a = *e.kids[k];
            if (k == 0 && a.kind == ExprKind::Index &&
                (e.text == "texture" || e.text == "environment" || e.text == "shadow")) {
                args.push_back(expr(*a.kids[0]));
                Value c = expr(*a.kids[1]);
                if (!args.back().type.isString() || !c.type.isFloat() || c.varying)
                    throw CompileError(a.pos, "a texture channel is \"name\"[uniform float]");
                channel = c.reg;
                continue;
            }
            args.push_back(expr(a));
        }
        const Builtin *best = nullptr;
        bool known = false;
        int bestScore = 1 << 30;
        for (const Builtin &b : table) {
            if (e.text != b.name) continue;
            known = true;
            int score = match(b, args);
            if (score >= 0 && score < bestScore) best = &b, bestScore = score;
        }
        if (!known) throw CompileError(e.pos, "undefined function '" + e.text + "'");
        if (!best) {
            std::string types;
            for (const Value &v : args) types += (types.empty() ? "" : ", ") + typeName(v.type);
            throw CompileError(e.pos, "no version of '" + e.text + "' takes (" + types + ")");
        }
        const Builtin &b = *best;
        const Signature sig = signature(b.params);
        const size_t fixed = sig.code.size();
        // Unify the generic arguments (g, t, T) to the widest.
        Base generic = Base::Float;
        for (size_t k = 0; k < fixed && k < args.size(); ++k) {
            char c = sig.code[k];
            if ((c == 'g' || c == 't' || c == 'T') && args[k].type.isTriple())
                generic = args[k].type.base;
            if (c == 'A' && args[k].type.element().isTriple()) generic = args[k].type.base;
        }
        char rc = b.ret[0];
        Type rt = (rc == 'g' || rc == 't' || rc == 'T') ? Type{generic} : codeType(rc);
        if (rc == 'r' || rc == 'R') {  // the context's type: float or a triple
            rt = Type{rc == 'r' ? Base::Float : Base::Color};
            if (hint.isFloat() || hint.isTriple()) rt = Type{hint.base};
        }
        if (rc == 'x') rt = Type::voidType();
        std::vector<int> regs;
        bool varying = (b.flags & AlwaysVarying) != 0;
        for (size_t k = 0; k < args.size(); ++k) {
            if (k < fixed && sig.output[k]) continue;
            varying = varying || args[k].varying;
        }
        for (size_t k = 0; k < args.size(); ++k) {
            Value v = args[k];
            std::string what = "argument " + std::to_string(k + 1) + " of '" + e.text + "'";
            if (k < fixed && sig.output[k]) {
                const Expr &a = *e.kids[k];
                if (a.kind != ExprKind::Name)
                    throw CompileError(a.pos, what + " is an output: it must be a variable");
                Symbol &s = resolve(a.text, a.pos);
                Value result{s.reg, s.type, varying};
                checkStorage(s, result, a.pos);
                markWritten(s);
                regs.push_back(s.reg);
                continue;
            }
            if (k < fixed) {
                char c = sig.code[k];
                Type want = (c == 'g' || c == 't' || c == 'T') ? Type{generic} : codeType(c);
                if (c != 'a' && want.base != Base::Void)
                    v = convert(v, want, e.kids[k]->pos, what.c_str());
            }
            regs.push_back(v.reg);
        }
        if (channel >= 0) {
            regs.push_back(constString("__channel").reg);
            regs.push_back(channel);
        }
        if ((b.flags & ColorSpaceName) && !args.empty() && isConstant(args[0].reg) &&
            args[0].type.isString() && !isColorSpace(prog_->regs[size_t(args[0].reg)].strings[0]))
            throw CompileError(
                e.kids[0]->pos,
                "unknown colour space \"" + prog_->regs[size_t(args[0].reg)].strings[0] + "\"");
        if (b.flags & NeedsDerivs) {
            prog_->usesDerivatives = true;
            for (int r : regs) prog_->regs[size_t(r)].clearFirst = true;
        }
        if (b.flags & NeedsLights) prog_->usesLights = true;
        if (b.flags & ReadsTextures) prog_->readsTextures = true;
        if (b.flags & SpaceName) prog_->usesSpaces = true;
        if (e.text == "lightsource") prog_->usesLightsource = true;
        int dst = -1;
        if (rt.base != Base::Void) dst = newReg(rt, varying && rt.base != Base::String);
        bool pure = (b.flags & Pure) != 0;
        for (size_t k = 0; k < fixed && k < args.size(); ++k) pure = pure && !sig.output[k];
        emit(b.kernel, dst, regs, e.pos, pure, int(fixed), e.text, &b);
        if (dst < 0) return Value{-1, rt, false};
        return valueOf(dst);
    }

    int match(const Builtin &b, const std::vector<Value> &args) const {
        const Signature sig = signature(b.params);
        const size_t fixed = sig.code.size();
        if (args.size() < fixed) return -1;
        if (args.size() > fixed && !sig.more && !(b.flags & OptionalPairs)) return -1;
        if ((b.flags & OptionalPairs) && (args.size() - fixed) % 2 != 0) return -1;
        int score = 0;
        for (size_t k = 0; k < fixed; ++k) {
            int f = fit(sig.code[k], args[k].type);
            if (sig.output[k] && f > 1) f = -1;  // an output takes its own type
            if (f < 0) return -1;
            score += f;
        }
        if (b.flags & OptionalPairs)
            for (size_t k = fixed; k < args.size(); k += 2)
                if (!args[k].type.isString()) return -1;
        return score;
    }

    // ---- statements ----
    void statement(const Stmt &s) {
        switch (s.kind) {
            case StmtKind::Expr:
                expr(*s.expr);
                return;
            case StmtKind::Decl:
                declaration(s);
                return;
            case StmtKind::Block: {
                scopes_.emplace_back();
                for (const StmtPtr &b : s.body) statement(*b);
                scopes_.pop_back();
                return;
            }
            case StmtKind::If:
                ifStatement(s);
                return;
            case StmtKind::While:
            case StmtKind::For:
                loop(s);
                return;
            case StmtKind::Break:
            case StmtKind::Continue:
                leave(s);
                return;
            case StmtKind::Return:
                returnStatement(s);
                return;
            case StmtKind::Illuminance:
            case StmtKind::Illuminate:
            case StmtKind::Solar:
                lighting(s);
                return;
            case StmtKind::Function:
                scopes_.back().functions.emplace(s.function->name, s.function.get());
                return;
        }
    }

    void declaration(const Stmt &s) {
        for (const VarDef &v : s.vars) {
            if (v.isExtern) {
                scopes_.back().externs.insert(v.name);
                continue;
            }
            if (v.type.arraySize < 0) throw CompileError(v.pos, "an array needs a length");
            if (v.output) throw CompileError(v.pos, "'output' belongs to parameters");
            bool varying = v.type.storage == Storage::Varying ||
                           (v.type.storage == Storage::Default && inf_.varying.count(&v)) ||
                           (v.type.storage == Storage::Default && v.type.base != Base::String &&
                            varyingCtx_ > 0);
            if (v.type.base == Base::String) varying = false;
            int reg = newReg(v.type, varying, v.name);
            Symbol sym{reg, regType(reg), &v, v.type.storage == Storage::Uniform, false, v.name};
            scopes_.back().vars[v.name] = sym;
            if (!v.init) continue;
            if (v.init->kind == ExprKind::ArrayInit) {
                arrayInit(scopes_.back().vars[v.name], *v.init);
                continue;
            }
            Value init = exprAs(*v.init, v.type);
            assign(scopes_.back().vars[v.name], nullptr, init, v.pos);
        }
    }

    Value condition(const Expr &e) {
        Value c = expr(e);
        if (!c.type.isFloat())
            throw CompileError(
                e.pos, "a condition must be a float or a comparison, not a " + typeName(c.type));
        return c;
    }

    void ifStatement(const Stmt &s) {
        Value c = condition(*s.expr);
        Node node;
        node.kind = NodeKind::If;
        node.cond = c.reg;
        node.depth = depth_;
        node.pos = s.pos;
        if (isConstant(c.reg)) {  // a constant condition keeps only its branch
            bool on = prog_->regs[size_t(c.reg)].init[0] != 0;
            if (on)
                statementScoped(*s.body[0]);
            else if (s.body.size() > 1)
                statementScoped(*s.body[1]);
            return;
        }
        std::vector<Node> *outer = cur_;
        varyingCtx_ += c.varying;
        cur_ = &node.a;
        statementScoped(*s.body[0]);
        if (s.body.size() > 1) {
            cur_ = &node.b;
            statementScoped(*s.body[1]);
        }
        varyingCtx_ -= c.varying;
        cur_ = outer;
        cur_->push_back(std::move(node));
    }

    void statementScoped(const Stmt &s) {
        scopes_.emplace_back();
        statement(s);
        scopes_.pop_back();
    }

    void loop(const Stmt &s) {
        scopes_.emplace_back();
        if (s.init) statement(*s.init);
        Node node;
        node.kind = NodeKind::Loop;
        node.depth = depth_;
        node.pos = s.pos;
        std::vector<Node> *outer = cur_;
        loops_.push_back({depth_, &s});
        ++depth_;
        prog_->loopLevels = std::max(prog_->loopLevels, depth_);
        int exitCtx = inf_.varyingExit.count(&s) ? 1 : 0;
        varyingCtx_ += exitCtx;
        cur_ = &node.a;
        Value c = s.expr ? condition(*s.expr) : constFloat(1);
        if (isConstant(c.reg) && prog_->regs[size_t(c.reg)].init[0] == 0) {
            varyingCtx_ -= exitCtx;
            --depth_;
            loops_.pop_back();
            cur_ = outer;
            scopes_.pop_back();
            return;
        }
        node.cond = c.reg;
        varyingCtx_ += c.varying;
        cur_ = &node.b;
        statementScoped(*s.body[0]);
        cur_ = &node.c;
        if (s.step) expr(*s.step);
        varyingCtx_ -= c.varying + exitCtx;
        --depth_;
        loops_.pop_back();
        cur_ = outer;
        cur_->push_back(std::move(node));
        scopes_.pop_back();
    }

    void leave(const Stmt &s) {
        size_t available = loops_.size() - functions_.back().loopsAtEntry;
        const char *what = s.kind == StmtKind::Break ? "break" : "continue";
        if (size_t(s.levels) > available)
            throw CompileError(s.pos, std::string(what) + " " + std::to_string(s.levels) +
                                          " outside " + std::to_string(s.levels) + " loop" +
                                          (s.levels > 1 ? "s" : ""));
        const LoopCtx &target = loops_[loops_.size() - size_t(s.levels)];
        if (varyingCtx_ > 0)
            for (size_t k = loops_.size() - size_t(s.levels); k < loops_.size(); ++k)
                inf_.mark(inf_.varyingExit, loops_[k].stmt);
        Node node;
        node.kind = s.kind == StmtKind::Break ? NodeKind::Break : NodeKind::Continue;
        node.target = target.level;
        node.pos = s.pos;
        cur_->push_back(std::move(node));
    }

    void returnStatement(const Stmt &s) {
        FunctionCtx &f = functions_.back();
        if (s.expr) {
            if (f.returnReg < 0)
                throw CompileError(s.pos, "'" + f.def->name + "' returns no value");
            Value v = exprAs(*s.expr, f.def->returnType);
            v = convert(v, f.def->returnType, s.pos, "return");
            if ((v.varying || varyingCtx_ > 0) && !isVarying(f.returnReg))
                inf_.mark(inf_.varying, f.def);
            else
                emit(ops::copy, f.returnReg, {v.reg}, s.pos, false);
        } else if (f.returnReg >= 0) {
            throw CompileError(s.pos, "return without a value in '" + f.def->name + "'");
        }
        if (varyingCtx_ > 0) inf_.mark(inf_.varyingExit, f.def);
        Node node;
        node.kind = NodeKind::Break;
        node.target = f.scopeLevel;
        node.pos = s.pos;
        cur_->push_back(std::move(node));
    }

    void lighting(const Stmt &s) {
        Node node;
        node.kind = s.kind == StmtKind::Illuminance  ? NodeKind::Illuminance
                    : s.kind == StmtKind::Illuminate ? NodeKind::Illuminate
                                                     : NodeKind::Solar;
        node.depth = depth_;
        node.pos = s.pos;
        std::vector<Value> args;
        for (const ExprPtr &a : s.args) args.push_back(expr(*a));
        size_t first = 0;
        if (node.kind == NodeKind::Illuminance) {
            if (shader_.kind == ShaderKind::Light)
                throw CompileError(s.pos,
                                   "illuminance belongs in surface, volume and "
                                   "displacement shaders");
            if (!args.empty() && args[0].type.isString()) node.args[0] = args[0].reg, first = 1;
            size_t n = args.size() - first;
            if (n != 1 && n != 3)
                throw CompileError(s.pos,
                                   "illuminance takes ([category,] position [, axis, "
                                   "angle])");
            node.args[1] = convert(args[first], Type{Base::Point}, s.pos, "illuminance").reg;
            if (n == 3) {
                node.args[2] =
                    convert(args[first + 1], Type{Base::Vector}, s.pos, "illuminance").reg;
                node.args[3] =
                    convert(args[first + 2], Type{Base::Float}, s.pos, "illuminance").reg;
            }
            prog_->usesLights = true;
        } else {
            if (shader_.kind != ShaderKind::Light)
                throw CompileError(
                    s.pos, std::string(node.kind == NodeKind::Solar ? "solar" : "illuminate") +
                               " belongs in light shaders");
            prog_->hasIlluminate = true;
            size_t n = args.size();
            if (node.kind == NodeKind::Illuminate) {
                if (n != 1 && n != 3)
                    throw CompileError(s.pos, "illuminate takes (position [, axis, angle])");
                node.args[1] = convert(args[0], Type{Base::Point}, s.pos, "illuminate").reg;
                first = 1;
            } else if (n != 0 && n != 2) {
                throw CompileError(s.pos, "solar takes ([axis, angle])");
            }
            if (n - first == 2) {
                node.args[2] = convert(args[first], Type{Base::Vector}, s.pos, "light axis").reg;
                node.args[3] =
                    convert(args[first + 1], Type{Base::Float}, s.pos, "light angle").reg;
            }
        }
        // L and Cl exist for the body, and the interpreter knows where (and Ps, where L starts).
        if (node.kind == NodeKind::Illuminate) resolve("Ps", s.pos);
        resolve("L", s.pos);
        resolve("Cl", s.pos);
        markWritten(resolve("L", s.pos));
        if (node.kind != NodeKind::Illuminance) markWritten(resolve("Cl", s.pos));
        std::vector<Node> *outer = cur_;
        cur_ = &node.a;
        ++varyingCtx_;
        statementScoped(*s.body[0]);
        --varyingCtx_;
        cur_ = outer;
        cur_->push_back(std::move(node));
    }

    // ---- dead code ----
    void collectUses(const std::vector<Node> &nodes, std::vector<char> &live, bool &changed) {
        auto use = [&](int r) {
            if (r >= 0 && !live[size_t(r)]) live[size_t(r)] = 1, changed = true;
        };
        for (const Node &n : nodes) {
            if (n.kind == NodeKind::Op) {
                bool impure = !n.op.builtin ? false : !(n.op.builtin->flags & Pure);
                if (n.op.kernel == ops::indexSet || n.op.kernel == ops::componentSet ||
                    n.op.kernel == ops::stringIndexSet)
                    impure = impure || (n.op.dst >= 0 && live[size_t(n.op.dst)]);
                if (impure || (n.op.dst >= 0 && live[size_t(n.op.dst)]) || n.op.dst < 0) {
                    for (int a : n.op.args) use(a);
                    if (impure) use(n.op.dst);
                }
                continue;
            }
            use(n.cond);
            for (int a : n.args) use(a);
            collectUses(n.a, live, changed);
            collectUses(n.b, live, changed);
            collectUses(n.c, live, changed);
        }
    }

    void prune(std::vector<Node> &nodes, const std::vector<char> &live) {
        std::vector<Node> kept;
        for (Node &n : nodes) {
            if (n.kind == NodeKind::Op) {
                bool pure = !n.op.builtin || (n.op.builtin->flags & Pure);
                if (pure && n.op.dst >= 0 && !live[size_t(n.op.dst)]) continue;
            } else {
                prune(n.a, live);
                prune(n.b, live);
                prune(n.c, live);
            }
            kept.push_back(std::move(n));
        }
        nodes = std::move(kept);
    }

    // Visits every register a node list names, in program order: `at` numbers each operation,
    // and each control node twice (where it begins, and where its body ends).
    template <typename F>
    static void forEachUse(std::vector<Node> &nodes, int &at, F &&f,
                           std::vector<std::pair<int, int>> *repeats) {
        for (Node &n : nodes) {
            const int begin = at++;
            if (n.kind == NodeKind::Op) {
                f(n.op.dst, begin);
                for (int &a : n.op.args) f(a, begin);
                continue;
            }
            f(n.cond, begin);
            for (int &a : n.args) f(a, begin);
            forEachUse(n.a, at, f, repeats);
            forEachUse(n.b, at, f, repeats);
            forEachUse(n.c, at, f, repeats);
            const int end = at++;
            // A loop's condition and a light loop's cone are read on every pass.
            f(n.cond, end);
            for (int &a : n.args) f(a, end);
            bool again = n.kind == NodeKind::Loop || n.kind == NodeKind::Illuminance ||
                         n.kind == NodeKind::Illuminate || n.kind == NodeKind::Solar;
            if (again && repeats) repeats->push_back({begin, end});
        }
    }

    // Temporaries whose lifetimes do not overlap share one register of their type, so a batch's
    // register file holds what is live at once, not one register per operation (a few kB per
    // point for a long shader otherwise). Registers left with no use take no room.
    void shareTemporaries() {
        std::vector<Register> &regs = prog_->regs;
        const int count = int(regs.size());
        auto movable = [&](int r) {
            const Register &g = regs[size_t(r)];
            return g.name.empty() && !g.constant && g.init.empty() && g.type.base != Base::String;
        };
        std::vector<int> first(size_t(count), INT32_MAX), last(size_t(count), -1);
        std::vector<char> used(size_t(count), 0);
        std::vector<std::pair<int, int>> loops;
        auto span = [&](int &r, int at) {
            if (r < 0) return;
            used[size_t(r)] = 1;
            first[size_t(r)] = std::min(first[size_t(r)], at);
            last[size_t(r)] = std::max(last[size_t(r)], at);
        };
        int at = 0;
        for (Parameter &p : prog_->params) forEachUse(p.init, at, span, &loops);
        forEachUse(prog_->body, at, span, &loops);
        for (const GlobalBinding &g : prog_->globals) used[size_t(g.reg)] = 1;
        for (const Parameter &p : prog_->params) used[size_t(p.reg)] = 1;
        // A value live across a loop's boundary is live for the whole loop: the loop reads it
        // again on its next pass.
        for (bool changed = true; changed;) {
            changed = false;
            for (auto [b, e] : loops)
                for (int r = 0; r < count; ++r) {
                    int &f = first[size_t(r)], &l = last[size_t(r)];
                    if (l < 0 || f > e || l < b || (f >= b && l <= e)) continue;
                    if (f > b) f = b, changed = true;
                    if (l < e) l = e, changed = true;
                }
        }
        std::vector<int> order;
        for (int r = 0; r < count; ++r)
            if (used[size_t(r)] && movable(r)) order.push_back(r);
        std::sort(order.begin(), order.end(),
                  [&](int a, int b) { return first[size_t(a)] < first[size_t(b)]; });
        // Per register kept, the last position its current temporary is read at; a temporary
        // takes a kept register of its type and storage that is free strictly before it starts
        // (never the same operation: a kernel may read its arguments across points as it writes).
        std::vector<int> target(static_cast<size_t>(count));
        for (int r = 0; r < count; ++r) target[size_t(r)] = r;
        std::vector<int> kept;
        std::vector<int> busyUntil(size_t(count), -1);
        for (int r : order) {
            const Register &g = regs[size_t(r)];
            int home = -1;
            for (int k : kept) {
                const Register &h = regs[size_t(k)];
                if (busyUntil[size_t(k)] < first[size_t(r)] && h.type.base == g.type.base &&
                    h.type.arraySize == g.type.arraySize && h.varying == g.varying) {
                    home = k;
                    break;
                }
            }
            if (home < 0) kept.push_back(home = r);
            target[size_t(r)] = home;
            busyUntil[size_t(home)] = last[size_t(r)];
            if (g.clearFirst) regs[size_t(home)].clearFirst = true;
        }
        for (int r = 0; r < count; ++r)
            if (!used[size_t(r)] || target[size_t(r)] != r) regs[size_t(r)].slots = 0;
        auto rename = [&](int &r, int) {
            if (r >= 0) r = target[size_t(r)];
        };
        at = 0;
        for (Parameter &p : prog_->params) forEachUse(p.init, at, rename, nullptr);
        forEachUse(prog_->body, at, rename, nullptr);
    }

    void removeDeadCode() {
        std::vector<char> live(prog_->regs.size(), 0);
        for (const GlobalBinding &g : prog_->globals) live[size_t(g.reg)] = 1;
        for (const Parameter &p : prog_->params)
            if (p.output) live[size_t(p.reg)] = 1;
        bool changed = true;
        while (changed) {
            changed = false;
            collectUses(prog_->body, live, changed);
            for (const Parameter &p : prog_->params) collectUses(p.init, live, changed);
        }
        prune(prog_->body, live);
    }
};

}  // namespace

std::string defaultText(const Program &program, const Parameter &param) {
    const Register *value = &program.regs[size_t(param.reg)];  // no default: its zero value
    if (!param.init.empty()) {
        // A constant default compiles to one copy from a constant register.
        const Node &n = param.init[0];
        bool copy = param.init.size() == 1 && n.kind == NodeKind::Op && !n.op.args.empty() &&
                    (n.op.kernel == ops::copy || n.op.kernel == ops::copyString);
        if (!copy || !program.regs[size_t(n.op.args[0])].constant) return "(computed)";
        value = &program.regs[size_t(n.op.args[0])];
    }
    if (param.type.base == Base::String)
        return "\"" + (value->strings.empty() ? std::string() : value->strings[0]) + "\"";
    const int count = param.type.slots();
    std::string s = count > 1 ? "[" : "";
    for (int k = 0; k < count; ++k) {
        // A float widened to a colour or point repeats; no value at all is zero.
        float f = value->init.empty() ? 0.0f : value->init[value->init.size() == 1 ? 0 : size_t(k)];
        char buf[32];
        std::snprintf(buf, sizeof buf, "%g", f);
        if (k) s += ' ';
        s += buf;
    }
    return count > 1 ? s + "]" : s;
}

std::vector<const FunctionDef *> shadersIn(const TranslationUnit &unit) {
    std::vector<const FunctionDef *> out;
    for (const auto &d : unit.definitions)
        if (d->kind != ShaderKind::Function) out.push_back(d.get());
    return out;
}

std::shared_ptr<const Program> compile(const TranslationUnit &unit, const std::string &name,
                                       const CompileOptions &options) {
    const FunctionDef *shader = nullptr;
    for (const FunctionDef *d : shadersIn(unit))
        if (name.empty() || d->name == name) {
            shader = d;
            break;
        }
    if (!shader) {
        SourcePos pos;
        pos.file = unit.definitions.empty() ? "" : unit.definitions[0]->pos.file;
        throw CompileError(pos, name.empty() ? "no shader is defined"
                                             : "no shader named '" + name + "' is defined");
    }
    Inference inf;
    for (int pass = 0; pass < 16; ++pass) {
        inf.changed = false;
        auto program = Compiler(unit, *shader, options, inf).run();
        if (!inf.changed) return program;
    }
    throw CompileError(shader->pos, "uniform/varying inference did not settle");
}

}  // namespace penumbra::rsl
