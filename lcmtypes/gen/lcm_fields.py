#!/usr/bin/python3
"""Generates dbhg/fields.hpp from the project's .lcm files: for every type a function

    void Fields(const dbhg::T& m, const std::string& path, FieldList* out);

that lists every field as (path, value), arrays element by element up to their count, nested
types recursively. `dbhg_sequencer --replay` and `ubf_controller --replay` name the first field in
which a replayed message differs from the recorded one with it (docs/CONTRACTS.md, "Replay").

    lcm_fields.py OUT.hpp TYPE.lcm...
"""
import re
import sys

PRIMITIVES = {"int8_t", "int16_t", "int32_t", "int64_t", "float", "double", "boolean", "string", "byte"}


def parse(path):
    text = open(path).read()
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    m = re.search(r"struct\s+(\w+)\s*\{(.*)\}", text, re.S)
    if not m:
        raise SystemExit("%s: no struct" % path)
    name, body = m.group(1), m.group(2)
    fields = []
    for decl in body.split(";"):
        decl = decl.strip()
        if not decl or decl.startswith("const "):
            continue
        fm = re.match(r"(\w+)\s+(\w+)((?:\s*\[\s*\w+\s*\])*)$", decl, re.S)
        if not fm:
            raise SystemExit("%s: cannot read the field '%s'" % (path, decl))
        ftype, fname, dims = fm.group(1), fm.group(2), re.findall(r"\[\s*(\w+)\s*\]", fm.group(3))
        fields.append((ftype, fname, dims))
    return name, fields


def value_expr(ftype, expr):
    if ftype == "string":
        return "Quote(%s)" % expr
    if ftype == "boolean":
        return "std::string((%s) ? \"true\" : \"false\")" % expr
    if ftype in ("float", "double"):
        return "Number(static_cast<double>(%s))" % expr
    return "std::to_string(static_cast<long long>(%s))" % expr


def count_expr(dim, container):
    if dim.isdigit():
        return dim
    return ("std::min<long long>(static_cast<long long>(m.%s), static_cast<long long>(std::size(%s)))"
            % (dim, container))


def emit(name, fields, out):
    out.append("inline void Fields(const dbhg::%s& m, const std::string& path, FieldList* out) {" % name)
    out.append("  (void)m;")
    for ftype, fname, dims in fields:
        p = 'path + "%s"' % ("." + fname)
        if len(dims) > 1:
            # Outer dimensions as loops; an int8 innermost fixed dimension is a row of text.
            text_rows = ftype in ("int8_t", "byte") and dims[-1].isdigit()
            loops = dims[:-1] if text_rows else dims
            expr, path_expr, indent = "m." + fname, p, "  "
            for depth, d in enumerate(loops):
                var = "i%d" % depth
                out.append("%sfor (long long %s = 0; %s < %s; ++%s) {" % (indent, var, var, count_expr(d, expr), var))
                expr = "%s[static_cast<std::size_t>(%s)]" % (expr, var)
                path_expr = '%s + "[" + std::to_string(%s) + "]"' % (path_expr, var)
                indent += "  "
            if text_rows:
                out.append("%sout->emplace_back(%s, Quote(FixedText(%s)));" % (indent, path_expr, expr))
            elif ftype in PRIMITIVES:
                out.append("%sout->emplace_back(%s, %s);" % (indent, path_expr, value_expr(ftype, expr)))
            else:
                out.append("%sFields(%s, %s, out);" % (indent, expr, path_expr))
            for depth in range(len(loops)):
                indent = indent[:-2]
                out.append("%s}" % indent)
            continue
        dim = dims[0] if dims else None
        if dim is None:
            if ftype in PRIMITIVES:
                out.append("  out->emplace_back(%s, %s);" % (p, value_expr(ftype, "m." + fname)))
            else:
                out.append("  Fields(m.%s, %s, out);" % (fname, p))
            continue
        if dim.isdigit():
            if ftype == "int8_t" or ftype == "byte":
                # Fixed byte arrays are names or text in this project: shown up to their NUL.
                out.append("  out->emplace_back(%s, Quote(FixedText(m.%s)));" % (p, fname))
                continue
            count = dim
        else:
            count = count_expr(dim, "m." + fname)
        out.append("  for (long long i = 0; i < %s; ++i) {" % count)
        ep = '%s + "[" + std::to_string(i) + "]"' % p
        el = "m.%s[static_cast<std::size_t>(i)]" % fname
        if ftype in PRIMITIVES:
            out.append("    out->emplace_back(%s, %s);" % (ep, value_expr(ftype, el)))
        else:
            out.append("    Fields(%s, %s, out);" % (el, ep))
        out.append("  }")
    out.append("}")
    out.append("")


def main():
    if len(sys.argv) < 3:
        raise SystemExit(__doc__)
    types = [parse(p) for p in sys.argv[2:]]
    names = {n for n, _ in types}
    # Emit nested types first (a type after every type it contains).
    order, done = [], set()

    def visit(n):
        if n in done:
            return
        done.add(n)
        for ftype, _, _dims in dict(types)[n]:
            if ftype in names:
                visit(ftype)
        order.append(n)

    for n, _ in types:
        visit(n)
    out = ["// Generated by lcmtypes/gen/lcm_fields.py from the .lcm files: do not edit.",
           "#pragma once", "", "#include <algorithm>", "#include <cstdio>", "#include <iterator>",
           "#include <string>", "#include <utility>", "#include <vector>", ""]
    for n in order:
        out.append('#include "dbhg/%s.hpp"' % n)
    out += ["", "namespace dbhg::fields {", "",
            "using FieldList = std::vector<std::pair<std::string, std::string>>;", "",
            "inline std::string Quote(const std::string& s) { return \"\\\"\" + s + \"\\\"\"; }",
            "template <std::size_t N>",
            "std::string FixedText(const std::int8_t (&a)[N]) {",
            "  std::size_t n = 0;",
            "  while (n < N && a[n] != 0) ++n;",
            "  return std::string(reinterpret_cast<const char*>(a), n);",
            "}",
            "inline std::string Number(double v) {",
            "  char b[40];",
            "  std::snprintf(b, sizeof b, \"%.17g\", v);",
            "  return b;",
            "}", ""]
    for n in order:
        out.append("inline void Fields(const dbhg::%s& m, const std::string& path, FieldList* out);" % n)
    out.append("")
    for n in order:
        emit(n, dict(types)[n], out)
    out += ["}  // namespace dbhg::fields", ""]
    open(sys.argv[1], "w").write("\n".join(out))


if __name__ == "__main__":
    main()
