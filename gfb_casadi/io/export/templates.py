"""Text templates of the files ``gfb export`` writes (see :mod:`gfb_casadi.io.export`).

Kept as Python strings so that they ship with the package without package-data.
Placeholders are ``@NAME@`` (filled by :func:`fill`); ``$`` is left alone for make.
"""
from __future__ import annotations

import re


def fill(template: str, **values) -> str:
    """Replace every ``@KEY@`` of ``template`` by ``str(values[KEY])``."""
    out = template
    for key, val in values.items():
        out = out.replace(f"@{key}@", str(val))
    left = sorted(set(re.findall(r"@[A-Z0-9_]+@", out)))
    if left:
        raise KeyError(f"unfilled placeholders: {left}")
    return out


MAKEFILE = """\
# Builds the generated model of case '@CASE@' with a plain C compiler; no Python, no CasADi.
#   make            -> lib@BASE@.so (shared library) and @PREFIX@_example (example program)
#   make run        -> runs the example: f and its Jacobians at the initial state
CC ?= cc
CFLAGS ?= -O2
LDLIBS = -lm

all: lib@BASE@.so @PREFIX@_example

# the generated source is compiled once (-fPIC) and used by both targets
@BASE@.o: @BASE@.c @BASE@.h
\t$(CC) $(CFLAGS) -fPIC -c @BASE@.c -o $@

lib@BASE@.so: @BASE@.o
\t$(CC) $(CFLAGS) -fPIC -shared @BASE@.o -o $@ $(LDLIBS)

@PREFIX@_example: @PREFIX@_example.c @BASE@.o @BASE@.h
\t$(CC) $(CFLAGS) @PREFIX@_example.c @BASE@.o -o $@ $(LDLIBS)

run: @PREFIX@_example
\t./@PREFIX@_example

clean:
\trm -f @BASE@.o lib@BASE@.so @PREFIX@_example

.PHONY: all run clean
"""


EXAMPLE_C = r"""/* Example for the exported model of case '@CASE@' (written by gfb export).
 *
 * Evaluates @PREFIX@_f, @PREFIX@_jac_y and @PREFIX@_jac_p at the initial state below (@INITIAL@,
 * also in @PREFIX@_model.json) and prints
 * one line per nonzero, in CCS order:
 *     <output> <row> <col> <value>      (value with %.17g; f is a column: col 0)
 * Build and run:  make run   (or: cc -O2 @PREFIX@_example.c @BASE@.c -o @PREFIX@_example -lm)
 */
#include <stdio.h>
#include <stdlib.h>
#include "@BASE@.h"

#define N_STATE @N_STATE@
#define N_PARAM @N_PARAM@

static const casadi_real t0[1] = {@T0@};
static const casadi_real y0[N_STATE] = {
@Y0@
};
static const casadi_real p0[N_PARAM] = {@P0@};

typedef int (*eval_fn)(const casadi_real **, casadi_real **, casadi_int *, casadi_real *, int);
typedef int (*work_fn)(casadi_int *, casadi_int *, casadi_int *, casadi_int *);
typedef const casadi_int *(*sparsity_fn)(casadi_int);

/* Evaluate fun(t0, y0, p0) and print its output 0.  The sparsity returned by
 * <fun>_sparsity_out is {nrow, ncol, colind[ncol+1], row[nnz]}, or {nrow, ncol, 1} when
 * the output is dense (CasADi's compact form). */
static int print_output(const char *label, eval_fn fun, work_fn work, sparsity_fn sparsity_out)
{
    casadi_int sz_arg, sz_res, sz_iw, sz_w, nrow, ncol, nnz, c, k, dense;
    const casadi_int *sp = sparsity_out(0);
    const casadi_real **arg;
    casadi_real **res, *w, *out;
    casadi_int *iw;
    int flag;

    work(&sz_arg, &sz_res, &sz_iw, &sz_w);
    nrow = sp[0];
    ncol = sp[1];
    dense = sp[2] == 1;                 /* a sparse pattern has colind[0] == 0 */
    nnz = dense ? nrow * ncol : sp[2 + ncol];
    arg = calloc(sz_arg > 3 ? sz_arg : 3, sizeof *arg);
    res = calloc(sz_res > 1 ? sz_res : 1, sizeof *res);
    iw = calloc(sz_iw > 0 ? sz_iw : 1, sizeof *iw);
    w = calloc(sz_w > 0 ? sz_w : 1, sizeof *w);
    out = calloc(nnz > 0 ? nnz : 1, sizeof *out);
    if (!arg || !res || !iw || !w || !out) {
        fprintf(stderr, "out of memory\n");
        return 1;
    }
    arg[0] = t0;
    arg[1] = y0;
    arg[2] = p0;
    res[0] = out;
    flag = fun(arg, res, iw, w, 0);
    if (flag) {
        fprintf(stderr, "%s: evaluation failed (%d)\n", label, flag);
    } else {
        for (c = 0; c < ncol; ++c) {
            casadi_int k0 = dense ? c * nrow : sp[2 + c];
            casadi_int k1 = dense ? (c + 1) * nrow : sp[3 + c];
            for (k = k0; k < k1; ++k) {
                casadi_int r = dense ? k - c * nrow : sp[3 + ncol + k];
                printf("%s %lld %lld %.17g\n", label, (long long)r, (long long)c, out[k]);
            }
        }
    }
    free(arg);
    free(res);
    free(iw);
    free(w);
    free(out);
    return flag != 0;
}

int main(void)
{
    int err = 0;
    printf("# case @CASE@: n_state %d, n_param %d\n", N_STATE, N_PARAM);
    err |= print_output("f", @PREFIX@_f, @PREFIX@_f_work, @PREFIX@_f_sparsity_out);
    err |= print_output("jac_y", @PREFIX@_jac_y, @PREFIX@_jac_y_work, @PREFIX@_jac_y_sparsity_out);
    err |= print_output("jac_p", @PREFIX@_jac_p, @PREFIX@_jac_p_work, @PREFIX@_jac_p_sparsity_out);
    return err;
}
"""


README = """\
# Generated model of case `@CASE@`

Written by `gfb export` (gfb_casadi @VERSION@, CasADi @CASADI_VERSION@). Plain C: building
and running it needs a C compiler and the math library only (no Python, no CasADi).

## Files

| file | what |
|---|---|
| `@BASE@.c`, `@BASE@.h` | the generated functions below and their header (`extern "C"` for C++) |
| `@PREFIX@_model.json` | sizes, state and parameter names, scale factors, work-vector sizes, the initial state, collocation data |
| `@PREFIX@_sparsity.json` | every output's sparsity pattern in CCS form: `{nrow, ncol, colind, row}` |
| `@PREFIX@_example.c` | example program: `f` and its Jacobians at the initial state, printed with `%.17g` |
| `Makefile` | `make` builds `lib@BASE@.so` and `@PREFIX@_example`; `make run` runs the example |

## The model

The rotor-bearing system of the case as one ODE `dy/dt = f(t, y, p)`, dimensionless:

* `t`: time `t = Lambda * t_SI`, with `Lambda = time_scale` = @TIME_SCALE@ 1/s;
* `y` (@N_STATE@,): the states, named in `state_names` (`rotor.node3.x`, `rotor.node3.x_dot`,
  `bearing.gfb1.pressure[12]`, ...); the SI value of state `i` is `state_scale[i] * y[i]`
  (m, rad, m/s, rad/s; bearing states are dimensionless, scale 1), and its SI rate is
  `Lambda * state_scale[i] * f[i]`;
* `p` (@N_PARAM@,): `@PARAM_NAMES@`. The speed is
  `Omega = Lambda * (omega_bar + accel_bar * t)` rad/s; `unbalance_factor` and
  `load_factor` multiply the unbalance forces and the static load (gravity). The SI value
  of parameter `k` is `param_scale[k] * p[k]` (rad/s, rad/s^2, -, -).

The initial state (`initial.t`, `initial.y`, `initial.p` in `@PREFIX@_model.json`, and
compiled into the example) is @INITIAL@ (`initial.kind`).

## Functions (stable names)

Inputs are dense column vectors or matrices (column-major); outputs are the nonzeros
of their sparsity pattern, in CCS order (column by column, rows ascending).

@FUNCTIONS@

Each function `F` comes with CasADi's standard companions: `F_work` (work-vector sizes),
`F_sparsity_in(i)`, `F_sparsity_out(i)`, `F_n_in()`, `F_n_out()`, `F_name_in(i)`,
`F_name_out(i)`, `F_checkout()`, `F_release(mem)`, `F_incref()`, `F_decref()`,
and macros `F_SZ_ARG`, `F_SZ_RES`, `F_SZ_IW`, `F_SZ_W` in the header. The file also
exports `@BASE@_casadi_version`, `@BASE@_casadi_int_size` and `@BASE@_casadi_real_size`.

## Calling convention

```c
int F(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int F_work(casadi_int* sz_arg, casadi_int* sz_res, casadi_int* sz_iw, casadi_int* sz_w);
const casadi_int* F_sparsity_out(casadi_int i);
```

* `casadi_real` is `double` and `casadi_int` is `long long int` (64 bit) unless defined
  otherwise before including the header (then compile the `.c` with the same definitions).
* `arg`: an array of `sz_arg` pointers; `arg[i]` points to input `i` (inputs in the order of
  the table). `res`: `sz_res` pointers; `res[i]` points to a buffer of `nnz` doubles for
  output `i` (a null pointer skips that output). `iw`, `w`: work vectors of `sz_iw`
  `casadi_int`s and `sz_w` `casadi_real`s (sizes in the table, or from `F_work`).
  The extra entries of `arg`/`res` beyond the inputs/outputs are scratch space.
* `mem`: pass 0. From several threads, give each thread its own `arg`, `res`, `iw`, `w` and
  take `mem = F_checkout()`, `F_release(mem)` after.
* Returns 0 on success.
* Sparsity: `F_sparsity_out(i)` returns `{nrow, ncol, colind[0..ncol], row[0..nnz-1]}`, or
  the compact `{nrow, ncol, 1}` for a dense output (a sparse pattern has `colind[0] = 0`).
  `nnz = colind[ncol]`. The same patterns are in `@PREFIX@_sparsity.json`.

@COLLOCATION@

## Build

```sh
make                          # uses cc; or: make CC=clang CFLAGS=-O3
cc -O2 -fPIC -shared @BASE@.c -o lib@BASE@.so -lm             # the library alone
cc -O2 @PREFIX@_example.c @BASE@.c -o @PREFIX@_example -lm    # the example alone
./@PREFIX@_example            # lines "<output> <row> <col> <value>"
```

## Use from other tools

Python (`ctypes`, numpy):
```python
import ctypes, numpy as np
lib = ctypes.CDLL("./lib@BASE@.so")
dp, ip = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_longlong)
sz = [ctypes.c_longlong() for _ in range(4)]
lib.@PREFIX@_f_work(*[ctypes.byref(s) for s in sz])
n_arg, n_res, n_iw, n_w = (s.value for s in sz)
t, y, p = np.zeros(1), np.zeros(@N_STATE@), np.zeros(@N_PARAM@)  # y, p: from @PREFIX@_model.json
f = np.zeros(@N_STATE@)
arg = (dp * max(n_arg, 3))(*[a.ctypes.data_as(dp) for a in (t, y, p)])
res = (dp * max(n_res, 1))(f.ctypes.data_as(dp))
iw, w = np.zeros(max(n_iw, 1), np.int64), np.zeros(max(n_w, 1))
assert lib.@PREFIX@_f(arg, res, iw.ctypes.data_as(ip), w.ctypes.data_as(dp), 0) == 0
```
Julia: `ccall((:@PREFIX@_f, "./lib@BASE@.so"), Cint, (Ptr{Ptr{Float64}}, Ptr{Ptr{Float64}},
Ptr{Int64}, Ptr{Float64}, Cint), arg, res, iw, w, 0)` with `arg = [pointer(t), pointer(y),
pointer(p)]` (padded to `sz_arg`). MATLAB: `loadlibrary('lib@BASE@.so', '@BASE@.h')` and
`calllib`, or compile a MEX gateway together with `@BASE@.c`.
"""


COLLOCATION = """\
## Collocation residual of one interval

For the periodic boundary-value problem on `tau in [0, 1]`, `dy/dtau = T f(T tau, y, p)`
(the scheme of `gfb_casadi.continuation.collocation`: @SCHEME@ points, `ncol` = @NCOL@).
On an interval `[tau0, tau0 + h]` the solution is the polynomial through its values
`Y[:, j]` at the `ncol + 1` equally spaced basis points `tau0 + h s_j`, `s_j = j / ncol`;
the residual at collocation point `k` (`z_k` in `collocation.z` of the JSON) is

    R[:, k] = sum_j D[k, j] / h * Y[:, j] - T * f(T * (tau0 + h z_k), sum_j L[k, j] Y[:, j], p)

with the Lagrange basis values `L` and derivatives `D` (ncol, ncol + 1) on `[0, 1]` from
`collocation.L` and `collocation.D` (row-major lists). `Y` is (n_state, ncol + 1), column-major
(state index fastest); `R` is (n_state, ncol); the Jacobian rows are `vec(R)` (index
`k * n_state + a`) and its columns `vec(Y)` (index `j * n_state + b`). Neighbouring intervals
share their end basis point; periodicity is `Y_last[:, ncol] = Y_first[:, 0]`.
For unbalance forcing the period is `T = 2 pi / omega_bar` (dimensionless time).
"""

NO_COLLOCATION = """\
## Collocation residual

Not exported: the case has no periodic analysis (`continuation` or `stability_map`);
`gfb_casadi.io.export.export_case(case, out_dir, collocation=True)` writes it anyway.
"""
