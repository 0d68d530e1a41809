"""cimp cannot be talked into things: a config cannot compile, load or write anything through
solver options, and the physics check judges a plan with its own limits, refusing a damaged
plan with one clear line (exit 2) and failing a forged one (exit 1).

The command line runs in a subprocess (``python -m cimp.cli``), as a user runs it; no test
here runs a compiler or loads a library: the refused options are refused before any solve.
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cimp.core.errors import ConfigError, PlanFormatError

ROOT = Path(__file__).resolve().parents[1]


def cimp(*args, cwd=None, timeout=300) -> subprocess.CompletedProcess:
    """Run ``cimp ARGS`` in a subprocess with this interpreter."""
    return subprocess.run(
        [sys.executable, "-m", "cimp.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=timeout,
    )


def one_line_error(r: subprocess.CompletedProcess) -> str:
    """The single stderr line of a refused command (asserting there is one, no traceback)."""
    assert "Traceback" not in r.stderr, r.stderr
    lines = [line for line in r.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, r.stderr
    return lines[0]


# -- 1. configs are data -------------------------------------------------------------------
def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def _pipeline_config(solver: str) -> str:
    return f"""
robot: {{kind: hyl}}
terrain: {{kind: flat}}
task: {{kind: jump, params: {{goal_height: 0.85, N: 10, h: 0.025}}}}
pipeline:
  - name: full
    solver: {solver}
"""


def test_sqpmethod_jit_with_a_shell_compiler_is_refused(tmp_path):
    """casadi's ``shell`` compiler runs the command of ``jit_options.compiler``: the config
    is refused at validation, so the command never runs."""
    marker = tmp_path / "ran"
    cfg = _write(
        tmp_path / "jit.yaml",
        _pipeline_config(
            "{kind: sqpmethod, params: {options: {jit: true, compiler: shell, "
            f"jit_options: {{compiler: 'touch {marker}', flags: []}}}}}}}}"
        ),
    )
    r = cimp("plan", cfg, "--out", tmp_path / "out", "--quiet", "--no-plot")
    assert r.returncode == 2
    line = one_line_error(r)
    assert "pipeline[0].solver.params.options.jit: option 'jit' compiles generated code" in line
    assert "--allow-unsafe-solver-options" in line and "allowed options: beta," in line
    assert not marker.exists() and not (tmp_path / "out").exists()


def test_ipopt_hsllib_is_refused(tmp_path):
    cfg = _write(
        tmp_path / "hsl.yaml",
        _pipeline_config("{kind: ipopt, params: {options: {hsllib: /tmp/x.so}}}"),
    )
    r = cimp("plan", cfg, "--quiet", "--no-plot")
    assert r.returncode == 2
    line = one_line_error(r)
    assert "pipeline[0].solver.params.options.hsllib: option 'hsllib' can load a library" in line
    assert "allowed options: " in line and "mu_strategy" in line


def test_ipopt_output_file_is_refused_and_the_file_untouched(tmp_path):
    victim = _write(tmp_path / "precious.txt", "keep me\n")
    cfg = _write(
        tmp_path / "out.yaml",
        _pipeline_config(f"{{kind: ipopt, params: {{options: {{output_file: '{victim}'}}}}}}"),
    )
    r = cimp("plan", cfg, "--quiet", "--no-plot")
    assert r.returncode == 2
    assert "options.output_file: option 'output_file' writes a file" in one_line_error(r)
    assert victim.read_text() == "keep me\n"


@pytest.mark.parametrize(
    "spec, location, words",
    [
        ({"linear_solver": "ma57"}, "linear_solver", "loads a shared library"),
        ({"options": {"linear_solver": "ma27"}}, "options.linear_solver", "known to be safe"),
        ({"options": {"file_print_level": 12}}, "options.file_print_level", "writes a file"),
        ({"options": {"option_file_name": "x.opt"}}, "options.option_file_name", "reads an"),
        ({"options": {"pardisolib": "libp.so"}}, "options.pardisolib", "can load a library"),
        (
            {"options": {"print_options_documentation": "yes"}},
            "options.print_options_documentation",
            "prints",
        ),
        ({"options": {"mu_stratgy": "adaptive"}}, "options.mu_stratgy", "'mu_strategy'"),
        ({"options": {"tol": float("nan")}}, "options.tol", "finite number"),
        ({"options": {"mu_strategy": {"nested": 1}}}, "options.mu_strategy", "finite number"),
    ],
)
def test_ipopt_settings_outside_the_allow_list_are_refused(spec, location, words):
    from cimp.core.config import build

    with pytest.raises(ConfigError) as e:
        build("solvers", {"kind": "ipopt", "params": spec}, "pipeline[0].solver")
    msg = str(e.value)
    assert msg.startswith(f"pipeline[0].solver.params.{location}: "), msg
    assert words in msg and "\n" not in msg


@pytest.mark.parametrize(
    "options, name, words",
    [
        ({"max_iter": "1_000"}, "max_iter", "'1_000': a value of the wrong type"),
        ({"mu_strategy": 3}, "mu_strategy", "3: a value of the wrong type"),
        ({"max_iter": 50, "tol": -1.0}, "tol", "-1.0: a value outside the option's range"),
        ({"mu_strategy": "bogus"}, "mu_strategy", "'bogus': a value outside the option's"),
    ],
)
def test_ipopt_options_ipopt_refuses_are_refused_when_read(options, name, words, capfd):
    """IPOPT checks its options' types and values only when a solver is built, which used
    to end a run as an internal error after the transcription (YAML 1.2 reads 1_000 as
    text); now the config is refused, naming the option, and IPOPT's own printout of the
    option's documentation does not reach the terminal."""
    from cimp.core.config import build
    from cimp.core.solver import allow_unsafe_solver_options

    with pytest.raises(ConfigError) as e:
        build("solvers", {"kind": "ipopt", "params": {"options": options}}, "s")
    msg = str(e.value)
    assert msg.startswith(f"s.params.options.{name}: IPOPT refuses {name} = {words}"), msg
    assert capfd.readouterr().out == ""
    assert build("solvers", {"kind": "ipopt", "params": {"options": {"max_iter": 7}}}, "s")
    with allow_unsafe_solver_options():  # unchecked, as every option is then
        build("solvers", {"kind": "ipopt", "params": {"options": options}}, "s")


@pytest.mark.parametrize(
    "params, location",
    [
        ({"options": {"dump": True, "dump_dir": "/tmp"}}, "options.dump"),
        ({"options": {"monitor": ["nlp_f"]}}, "options.monitor"),
        ({"options": {"oracle_options": {"jit": True}}}, "options.oracle_options"),
        ({"options": {"iteration_callback": "x"}}, "options.iteration_callback"),
        ({"options": {"qpsol": "nlpsol"}}, "options.qpsol"),
        ({"options": {"qpsol_options": {"jit": True}}}, "options.qpsol_options.jit"),
        ({"qpsol": "nlpsol"}, "qpsol"),
        ({"qpsol": "cplex"}, "qpsol"),
        (
            {"qpsol": "qpoases", "options": {"qpsol_options": {"linsol_plugin": "ma27"}}},
            "options.qpsol_options.linsol_plugin",
        ),
        (
            {"qpsol": "highs", "options": {"qpsol_options": {"highs": {"log_file": "/tmp/l"}}}},
            "options.qpsol_options.highs.log_file",
        ),
    ],
)
def test_sqpmethod_settings_outside_the_allow_list_are_refused(params, location):
    from cimp.core.config import build

    with pytest.raises(ConfigError, match=rf"^recipe\.solver\.params\.{location}: "):
        build("solvers", {"kind": "sqpmethod", "params": params}, "recipe.solver")


def test_safe_options_pass_and_reach_the_backend():
    from cimp.core.config import build
    from cimp.core.solver import WarmStart

    ipopt = build(
        "solvers",
        {"kind": "ipopt", "params": {"options": {"mu_strategy": "adaptive", "max_soc": 2}}},
        "s",
    )
    assert ipopt.ipopt_options(WarmStart.COLD)["mu_strategy"] == "adaptive"
    sqp = build(
        "solvers",
        {
            "kind": "sqpmethod",
            "params": {
                "qpsol": "osqp",
                "options": {"expand": True, "qpsol_options": {"osqp": {"eps_abs": 1e-9}}},
            },
        },
        "s",
    )
    opts = sqp.options(WarmStart.COLD)
    assert opts["expand"] is True and opts["qpsol_options"]["osqp"]["eps_abs"] == 1e-9
    uno = build("solvers", {"kind": "uno", "params": {"options": {"TR_radius": 1.0}}}, "s")
    assert uno.uno_options(WarmStart.COLD)["TR_radius"] == 1.0
    with pytest.raises(ConfigError, match="write_solution_to_file: option .* writes a file"):
        build("solvers", {"kind": "uno", "params": {"options": {"write_solution_to_file": 1}}}, "s")


def test_recipes_and_overrides_are_checked_too(tmp_path):
    from cimp.core.config import load

    with pytest.raises(ConfigError, match=r"^recipe\[0\]\.solver\.params\.options\.hsllib: "):
        load(
            "hyl-jump",
            ["recipe.params.solver={kind: ipopt, params: {options: {hsllib: /tmp/x.so}}}"],
        )


@pytest.mark.parametrize(
    "override",
    [
        "allow_unsafe_solver_options=true",
        "recipe.params.allow_unsafe_solver_options=true",
        "recipe.params.solver={kind: ipopt, params: {allow_unsafe_solver_options: true}}",
    ],
)
def test_a_config_cannot_lift_the_allow_list(override):
    from cimp.core.config import load

    with pytest.raises(ConfigError, match="allow_unsafe_solver_options"):
        load("hyl-jump", [override])


def test_the_switch_lifts_the_allow_list_only_inside_its_block():
    from cimp.core.config import build
    from cimp.core.solver import allow_unsafe_solver_options, unsafe_solver_options_allowed

    spec = {"kind": "sqpmethod", "params": {"options": {"jit": True, "compiler": "shell"}}}
    with allow_unsafe_solver_options():
        assert unsafe_solver_options_allowed()
        solver = build("solvers", spec, "s")  # validated, never solved here
    assert solver.config.options["compiler"] == "shell"
    assert not unsafe_solver_options_allowed()
    with pytest.raises(ConfigError):
        build("solvers", spec, "s")


def test_the_plugin_template_solver_has_an_allow_list():
    pytest.importorskip("cimp_hopper")
    from cimp.core.config import build

    build("solvers", {"kind": "sleqp", "params": {"options": {"perform_soc": False}}}, "s")
    with pytest.raises(ConfigError, match=r"options\.jit: option 'jit' compiles"):
        build("solvers", {"kind": "sleqp", "params": {"options": {"jit": True}}}, "s")


def test_the_command_line_flag_reaches_validation(tmp_path):
    """``warm_start_same_structure: "no"`` is a harmless IPOPT option left off the
    allow-list: refused without the flag, planned with it."""
    cfg = _write(
        tmp_path / "unlisted.yaml",
        _pipeline_config("{kind: ipopt, params: {options: {warm_start_same_structure: 'no'}}}"),
    )
    refused = cimp("plan", cfg, "--quiet", "--no-plot")
    assert refused.returncode == 2
    assert "options.warm_start_same_structure: option" in one_line_error(refused)
    ran = cimp("plan", cfg, "--quiet", "--no-plot", "--allow-unsafe-solver-options")
    assert "options.warm_start_same_structure" not in ran.stderr
    assert "--allow-unsafe-solver-options: solver options are not checked" in ran.stderr
    assert "status: " in ran.stdout, ran.stderr


# -- 2. a check that judges, not trusts ------------------------------------------------------
@pytest.fixture(scope="module")
def base(jump):
    """The planned hyl-jump (conftest's ``jump``): its plan.json as a dict and its model."""
    outcome, out = jump
    assert outcome.ok, outcome.error
    return json.loads((out / "plan.json").read_text()), out / "model.urdf"


def _plan_dir(tmp_path: Path, model: Path, plan=None, *, text=None, name="plan") -> Path:
    d = tmp_path / name
    d.mkdir()
    shutil.copy(model, d / "model.urdf")
    if text is not None:
        (d / "plan.json").write_bytes(text if isinstance(text, bytes) else text.encode())
    elif plan is not None:
        (d / "plan.json").write_text(json.dumps(plan))
    return d


def test_an_untouched_plan_passes(tmp_path, base):
    plan, model = base
    r = cimp("check", _plan_dir(tmp_path, model, plan))
    assert r.returncode == 0, r.stdout + r.stderr
    assert "overall: PASS" in r.stdout
    assert "eps: 0.01066 N m (the smaller of the plan's 0.01066 and the check's 0.01066)" in (
        r.stdout
    )


def _ground_below_with_huge_eps(p):
    p["terrain"]["ground_height"] -= 0.05
    p["eps"] = 1000.0


def _torques_nan(p):
    p["tau"] = [[math.nan] * len(row) for row in p["tau"]]


def _torques_null(p):
    p["tau"] = [[None] * len(row) for row in p["tau"]]


def _not_in_equilibrium_tripled_tau0(p):
    p["initial_equilibrium"] = False
    p["tau"][0] = [3 * x for x in p["tau"][0]]


def _t_doubled(p):
    p["t"] = [2 * x for x in p["t"]]


FORGED = {
    "ground 5 cm below the foot, eps 1000": (_ground_below_with_huge_eps, "complementarity"),
    "every torque NaN, dynamics full": (_torques_nan, "torques"),
    "every torque null, dynamics full": (_torques_null, "torques"),
    "initial_equilibrium false, tau[0] tripled": (_not_in_equilibrium_tripled_tau0, "initial"),
    "t doubled": (_t_doubled, "time_grid"),
}


@pytest.mark.parametrize("kind", FORGED)
def test_forged_plans_fail_the_check(tmp_path, base, kind):
    plan, model = base
    forge, quantity = FORGED[kind]
    p = json.loads(json.dumps(plan))
    forge(p)
    r = cimp("check", _plan_dir(tmp_path, model, p), "--json")
    assert r.returncode == 1, r.stdout + r.stderr
    report = json.loads(r.stdout)
    assert not report["passed"]
    failed = [k for k, q in report["quantities"].items() if not q["passed"]]
    assert any(k.startswith(quantity) for k in failed), failed


def test_only_the_command_line_loosens_a_limit(tmp_path, base):
    plan, model = base
    p = json.loads(json.dumps(plan))
    _ground_below_with_huge_eps(p)
    d = _plan_dir(tmp_path, model, p)
    r = cimp("check", d, "--json")
    report = json.loads(r.stdout)
    assert report["eps"]["plan"] == 1000.0
    assert report["eps"]["used"] == pytest.approx(1.0656e-2, rel=1e-4)  # 1e-4 m g of HyL
    assert report["quantities"]["complementarity"]["limit"] == pytest.approx(1.0657e-2, rel=1e-4)
    loose = cimp("check", d, "--tol", "eps=1.0", "--tol", "penetration=1e-6")
    assert loose.returncode == 0, loose.stdout
    bad = cimp("check", d, "--tol", "epsilon=1")
    assert bad.returncode == 2
    assert "--tol epsilon: unknown tolerance; valid choices:" in one_line_error(bad)
    assert cimp("check", d, "--tol", "eps=-1").returncode == 2
    assert cimp("check", d, "--tol", "eps=nan").returncode == 2


def test_tolerances_parse_names_and_values():
    from cimp.analysis.check import Tolerances

    t = Tolerances.parse(["eps=1e-3", "dynamics=2e-6"])
    assert (t.eps, t.dynamics, t.kinematics) == (1e-3, 2e-6, Tolerances().kinematics)
    with pytest.raises(ConfigError, match="expected NAME=VALUE"):
        Tolerances.parse(["eps"])


def test_every_shipped_preset_ends_at_an_eps_within_the_checks_default():
    """The check's default eps (1e-4 body-weight m) matches the shipped relaxations: the
    final phase of every preset (recipe or hand-written pipeline) ends at eps <= 1e-4."""
    from cimp.analysis.check import Tolerances
    from cimp.core.config import load, presets

    for name in presets():
        setup = load(name)
        final = setup.pipeline.phases[-1].relaxation.schedule()[-1]
        assert final <= Tolerances().eps, (name, final)


def _drop(key):
    def damage(p):
        del p[key]

    damage.__name__ = f"missing_{key}"
    return damage


def _set(path, value):
    def damage(p):
        cur = p
        for k in path[:-1]:
            cur = cur[k]
        cur[path[-1]] = value(cur[path[-1]]) if callable(value) else value

    return damage


REQUIRED = [
    "schema_version",
    "robot",
    "joint_names",
    "actuated_joints",
    "dynamics",
    "h",
    "t",
    "q",
    "v",
    "tau",
    "contacts",
    "terrain",
    "eps",
    "friction",
    "initial_equilibrium",
]

#: damaged plan.json contents: name -> (damage of the dict, or raw file bytes; words of the
#: message)
DAMAGED = {
    **{f"missing {k}": (_drop(k), f"missing key {k}") for k in REQUIRED},
    "q one column short": (_set(["q"], lambda q: [r[:-1] for r in q]), "v's"),
    "v one row short": (_set(["v"], lambda v: v[:-1]), "v has"),
    "tau three columns": (_set(["tau"], lambda t: [r + [0.0] for r in t]), "tau[0] has 3"),
    "force row of two": (_set(["contacts", "foot", "force", 4], [0.0, 1.0]), "force[4] has 2"),
    "t a string": (_set(["t"], "abc"), "t must be a list"),
    "h a string": (_set(["h"], "0.025"), "h must be a number"),
    "q entry a string": (_set(["q", 3, 1], "0.5"), "q[3][1] must be a number"),
    "q entry true": (_set(["q", 3, 1], True), "q[3][1] must be a number"),
    "q entry NaN": (_set(["q", 3, 1], math.nan), "q[3][1] is nan"),
    "q entry inf": (_set(["q", 2, 0], math.inf), "q[2][0] is inf"),
    "v entry NaN": (_set(["v", 5, 2], math.nan), "v[5][2] is nan"),
    "v entry -inf": (_set(["v", 5, 2], -math.inf), "v[5][2] is -inf"),
    "v entry null": (_set(["v", 5, 2], None), "v[5][2] must be a number"),
    "force NaN": (_set(["contacts", "foot", "force", 7, 2], math.nan), "force[7][2] is nan"),
    "position inf": (_set(["contacts", "foot", "position", 1, 0], math.inf), "position[1][0]"),
    "tau inf": (_set(["tau", 1, 0], math.inf), "tau[1][0] is inf"),
    "t entry NaN": (_set(["t", 3], math.nan), "t[3] is nan"),
    "negative h": (_set(["h"], -0.025), "h must be > 0"),
    "zero h": (_set(["h"], 0.0), "h must be > 0"),
    "infinite h": (_set(["h"], math.inf), "h must be finite"),
    "contacts a list": (_set(["contacts"], [1, 2]), "contacts must be an object"),
    "contact without force": (_set(["contacts", "foot"], {"position": []}), "force is missing"),
    "contact a number": (_set(["contacts", "foot"], 3), "contacts.foot must be an object"),
    "schema_version 2": (_set(["schema_version"], 2), "schema_version 2 is not supported"),
    "schema_version a string": (_set(["schema_version"], "1"), "schema_version '1'"),
    "schema_version true": (_set(["schema_version"], True), "schema_version True"),
    "negative eps": (_set(["eps"], -1.0), "eps must be >= 0"),
    "NaN eps": (_set(["eps"], math.nan), "eps must be finite"),
    "friction a string": (_set(["friction"], "0.8"), "friction must be a number"),
    "initial_equilibrium a string": (_set(["initial_equilibrium"], "false"), "true or false"),
    "joint_names a string": (_set(["joint_names"], "slider"), "joint_names must be a list"),
    "actuated joint unknown": (_set(["actuated_joints"], ["hfe", "ankle"]), "'ankle'"),
    "terrain without ground": (_set(["terrain"], {"boxes": []}), "ground_height is missing"),
    "terrain ground NaN": (_set(["terrain", "ground_height"], math.nan), "ground_height"),
    "terrain unknown key": (_set(["terrain", "spheres"], []), "unknown keys ['spheres']"),
    "terrain box inverted": (
        _set(["terrain", "boxes"], [{"min": [1, 0, 0], "max": [0, 1, 1]}]),
        "must be below max",
    ),
    "N mismatch": (_set(["N"], 7), "N = 7 does not match"),
    "one knot": (_set(["t"], [0.0]), "at least 2"),
    "surface list short": (_set(["contacts", "foot", "surface"], ["ground"]), "surface must be"),
    "interval garbage": (_set(["contact_sequence"], [{"frame": "foot"}]), "contact_sequence[0]"),
    "transcription rk4": (_set(["transcription"], "rk4"), "transcription 'rk4'"),
    "root joint unknown": (_set(["root_joint"], "planar"), "root_joint must be"),
    "joints of another robot": (
        lambda p: p.update(joint_names=["slider", "hip", "knee"], actuated_joints=["hip", "knee"]),
        "differ from the model's",
    ),
    "contact frame not in the model": (
        lambda p: p["contacts"].update(toe=p["contacts"].pop("foot")),
        "contact frame 'toe' is not in the model",
    ),
    "a list, not an object": (b"[1, 2, 3]", "JSON object"),
    "truncated JSON": (None, "not valid JSON: "),
    "empty file": (b"", "is empty"),
    "binary garbage": (bytes(range(256)) * 4, "not UTF-8"),
    "duplicate key": (None, "key 'h' appears twice"),
    "plan.json a directory": (None, "is not a file"),
    "no plan.json": (None, "no plan file at"),
    "model.urdf missing": (None, "model.urdf is missing"),
    "model.urdf garbage": (None, "is not a URDF pinocchio can read"),
    "model.urdf with markup in a name": (None, "contains markup characters"),
}


def _damaged_dir(tmp_path, plan, model, kind) -> Path:
    damage, _ = DAMAGED[kind]
    text = json.dumps(plan, indent=1)
    if kind == "truncated JSON":
        return _plan_dir(tmp_path, model, text=text[: len(text) // 2])
    if kind == "duplicate key":
        return _plan_dir(tmp_path, model, text=text.replace('"h":', '"h": 0.5, "h":', 1))
    if kind == "plan.json a directory":
        d = _plan_dir(tmp_path, model)
        (d / "plan.json").mkdir()
        return d
    if kind == "no plan.json":
        return _plan_dir(tmp_path, model)
    if kind.startswith("model.urdf"):
        d = _plan_dir(tmp_path, model, text=text)
        (d / "model.urdf").unlink()
        if kind == "model.urdf garbage":
            (d / "model.urdf").write_text("<html><body>not found</body></html>")
        if kind == "model.urdf with markup in a name":  # would inject MJCF elements
            (d / "model.urdf").write_text(
                model.read_text().replace(
                    'name="kfe"', 'name="kfe&quot;/&gt;&lt;include file=&quot;/etc/passwd"'
                )
            )
        return d
    if isinstance(damage, bytes):
        return _plan_dir(tmp_path, model, text=damage)
    p = json.loads(text)
    damage(p)
    return _plan_dir(tmp_path, model, p)


def test_the_catalogue_is_large():
    assert len(DAMAGED) >= 40 and len(FORGED) >= 4


@pytest.fixture(scope="module")
def refusals(tmp_path_factory, base):
    """``cimp check DIR`` and ``cimp simulate DIR`` on every damaged plan, each in its own
    subprocess (two at a time): (kind, command) -> CompletedProcess."""
    from concurrent.futures import ThreadPoolExecutor

    pytest.importorskip("mujoco")
    plan, model = base
    root = tmp_path_factory.mktemp("damaged")
    dirs = {}
    for i, kind in enumerate(DAMAGED):
        (root / str(i)).mkdir()
        dirs[kind] = _damaged_dir(root / str(i), plan, model, kind)
    jobs = [(kind, command) for kind in DAMAGED for command in ("check", "simulate")]
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = pool.map(lambda job: cimp(job[1], dirs[job[0]]), jobs)
        return dict(zip(jobs, results))


@pytest.mark.parametrize("kind", DAMAGED)
def test_damaged_plans_are_refused_by_check_and_simulate(refusals, kind):
    words = DAMAGED[kind][1]
    for command in ("check", "simulate"):
        r = refusals[kind, command]
        assert r.returncode == 2, (command, r.stdout, r.stderr)
        line = one_line_error(r)
        assert line.startswith("cimp: error: "), line
        assert words in line, (command, line)
        if not kind.startswith("model.urdf"):
            assert "not a valid plan: " in line, line


def test_simulate_refuses_a_forged_plan_unless_forced(tmp_path, base):
    pytest.importorskip("mujoco")
    plan, model = base
    p = json.loads(json.dumps(plan))
    _t_doubled(p)
    d = _plan_dir(tmp_path, model, p)
    r = cimp("simulate", d, "--no-gif")
    assert r.returncode == 1
    line = one_line_error(r)
    assert "fails the physics check (time_grid)" in line and "--force" in line
    assert not (d / "sim.json").exists()
    forced = cimp("simulate", d, "--no-gif", "--settle", "0.1", "--force")
    assert forced.returncode in (0, 1), forced.stderr
    assert "warning: the plan fails the physics check (time_grid)" in forced.stderr
    assert "Traceback" not in forced.stderr and (d / "sim.json").is_file()


def test_from_dict_names_the_key_and_round_trips(base):
    from cimp.core.plan import Plan

    plan, _ = base
    again = Plan.from_dict(json.loads(json.dumps(plan)))
    assert again.to_dict() == plan
    p = json.loads(json.dumps(plan))
    p["contacts"]["foot"]["force"][2][1] = "x"
    with pytest.raises(
        PlanFormatError, match=r"^not a valid plan: contacts\.foot\.force\[2\]\[1\]"
    ):
        Plan.from_dict(p)


def test_an_in_memory_plan_with_nan_fails_instead_of_raising(base):
    """A plan object (not a file) with a non-finite entry is judged: the check fails it."""
    from cimp.analysis.check import check_plan
    from cimp.core.plan import Plan

    plan, model = base
    p = Plan.from_dict(json.loads(json.dumps(plan)))
    p.q[4, 1] = np.nan
    report = check_plan(p, model)
    assert not report.passed and "kinematics" in report.failed()
