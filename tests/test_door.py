"""Trying to break cimp at the door: a catalogue of bad inputs, kills at chosen writes,
two runs into one folder, identical runs, and the exit status of every command.

Every catalogue entry runs ``python -m cimp.cli`` in a subprocess and must give exit
status 2, one line on stderr naming the problem, and no traceback — before any solve.
"""

from __future__ import annotations

import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

from cimp.core.config import load, load_raw, with_recipe
from cimp.core.errors import ConfigError
from cimp.run import DamagedResultError, OutputBusyError, ResultFolder, verify_files

ROOT = Path(__file__).resolve().parents[1]
HYL = ROOT / "cimp" / "robots" / "hyl"
#: a short, quick jump (the reproducibility and kill tests)
SHORT = ["--set", "task.params.N=20", "--quiet", "--no-plot"]
#: a solve stopped after 3 iterations: fails fast and still writes the complete result
STOPPED = ["--set", "recipe.params.solver={kind: ipopt, params: {max_iter: 3}}"]


def _env(**extra) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "CIMP_FAULT_AFTER"}
    env["PYTHONPATH"] = os.pathsep.join(
        [str(ROOT), str(ROOT / "examples" / "plugin_template"), env.get("PYTHONPATH", "")]
    )
    env.update(extra)
    return env


def cli(*args, cwd=None, timeout=300, **env) -> subprocess.CompletedProcess:
    """``python -m cimp.cli ARGS`` in a subprocess."""
    return subprocess.run(
        [sys.executable, "-m", "cimp.cli", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=cwd,
        env=_env(**env),
    )


# -- the catalogue ------------------------------------------------------------------------


@dataclass(frozen=True)
class Bad:
    """One bad input: the command line (``{d}`` is the folder of prepared files) and the
    fragments the one-line message must contain."""

    id: str
    args: tuple
    expect: tuple


def _robot(urdf, meta):
    return ("--set", f"robot={{kind: urdf, params: {{urdf: '{urdf}', metadata: '{meta}'}}}}")


def _plan(*args):
    return ("plan", *args, "--quiet")


def _preset(*sets):
    out = ["plan", "hyl-jump", "--quiet"]
    for s in sets:
        out += ["--set", s]
    return tuple(out)


URDF, META = HYL / "hyl.urdf", HYL / "hyl.yaml"
D = "{d}"

CATALOGUE = [
    # config files
    Bad("empty-file", _plan(f"{D}/empty.yaml"), ("empty.yaml", "empty")),
    Bad("comment-only", _plan(f"{D}/comment.yaml"), ("comment.yaml", "empty")),
    Bad("zero", _plan(f"{D}/zero.yaml"), ("zero.yaml", "mapping", "got 0")),
    Bad("false", _plan(f"{D}/false.yaml"), ("false.yaml", "mapping", "got False")),
    Bad("empty-list", _plan(f"{D}/list.yaml"), ("list.yaml", "mapping", "got []")),
    Bad("empty-mapping", _plan(f"{D}/emptymap.yaml"), ("emptymap.yaml", "sets nothing")),
    Bad("string", _plan(f"{D}/string.yaml"), ("string.yaml", "mapping", "'hello'")),
    Bad("sequence", _plan(f"{D}/seq.yaml"), ("seq.yaml", "mapping")),
    Bad(
        "duplicate-top-key",
        _plan(f"{D}/dup_top.yaml"),
        ("dup_top.yaml:4:", "duplicate key 'task'", "line 1", "line 4"),
    ),
    Bad(
        "duplicate-nested-key",
        _plan(f"{D}/dup_nested.yaml"),
        ("dup_nested.yaml:5:", "duplicate key 'N'", "line 4", "line 5"),
    ),
    Bad("yaml-unclosed", _plan(f"{D}/unclosed.yaml"), ("unclosed.yaml:2:", "invalid YAML")),
    Bad("yaml-tab", _plan(f"{D}/tab.yaml"), ("tab.yaml:2:", "invalid YAML")),
    Bad("yaml-indent", _plan(f"{D}/indent.yaml"), ("indent.yaml:3:", "invalid YAML")),
    Bad(
        "yaml-python-tag",
        _plan(f"{D}/python_tag.yaml"),
        ("python_tag.yaml:1:", "invalid YAML", "python/object"),
    ),
    Bad("toml-syntax", _plan(f"{D}/bad.toml"), ("bad.toml:1:", "invalid TOML")),
    Bad("toml-duplicate", _plan(f"{D}/dup.toml"), ("dup.toml:3:", "invalid TOML")),
    Bad("toml-empty", _plan(f"{D}/empty.toml"), ("empty.toml", "sets nothing")),
    Bad("binary-file", _plan(f"{D}/binary.yaml"), ("binary.yaml", "not UTF-8")),
    Bad("folder-as-config", _plan(f"{D}/conf.d"), ("conf.d", "folder")),
    Bad("missing-config", _plan(f"{D}/missing.yaml"), ("missing.yaml", "no such file")),
    Bad("unknown-top-key", _plan(f"{D}/typo.yaml"), ("terain", "unknown key", "terrain")),
    Bad("empty-pipeline", _plan(f"{D}/pipeline_empty.yaml"), ("pipeline", "at least 1")),
    Bad("phase-name-path", _plan(f"{D}/phase_name.yaml"), ("pipeline[0].name", "../../evil")),
    Bad("phase-h-inf", _plan(f"{D}/phase_h.yaml"), ("pipeline[0].h", "finite", "inf")),
    Bad("phase-N-zero", _plan(f"{D}/phase_n.yaml"), ("pipeline[0].N", "greater than", "1")),
    Bad("recipe-and-pipeline", _plan(f"{D}/both.yaml"), ("either a recipe or a pipeline",)),
    Bad("alias-bomb", _plan(f"{D}/bomb.yaml"), ("bomb.yaml", "values")),
    Bad("task-not-mapping", _plan(f"{D}/task_scalar.yaml"), ("task", "got 5")),
    Bad("unknown-terrain-kind", _plan(f"{D}/stairs.yaml"), ("terrain.kind", "stairs", "flat")),
    # --set values
    Bad("h-inf", _preset("task.params.h=.inf"), ("task.params.h", "finite", "inf")),
    Bad("h-nan", _preset("task.params.h=.nan"), ("task.params.h", "finite", "nan")),
    Bad("h-zero", _preset("task.params.h=0"), ("task.params.h", "greater than 0")),
    Bad("h-list", _preset("task.params.h=[]"), ("task.params.h", "valid number")),
    Bad("N-zero", _preset("task.params.N=0"), ("task.params.N", "greater than or equal")),
    Bad("N-fraction", _preset("task.params.N=2.5"), ("task.params.N", "integer", "2.5")),
    Bad("N-inf", _preset("task.params.N=.inf"), ("task.params.N", "inf")),
    Bad("N-huge", _preset("task.params.N=100000"), ("task.params.N", "1,000,010", "limit")),
    Bad(
        "refine-huge",
        _preset("recipe={kind: discovery, params: {refine_h: 1.0e-6}}"),
        ("recipe[", "refined", "limit"),
    ),
    Bad("goal-inf", _preset("task.params.goal_height=.inf"), ("goal_height", "finite")),
    Bad("goal-negative", _preset("task.params.goal_height=-1"), ("goal_height", "greater than")),
    Bad("goal-string", _preset("task.params.goal_height=high"), ("goal_height", "'high'")),
    Bad("goal-weight-inf", _preset("task.params.goal_weight=.inf"), ("goal_weight", "finite")),
    Bad("torque-weight-nan", _preset("task.params.torque_weight=nan"), ("torque_weight", "nan")),
    Bad("drop-inf", _preset("task.params.drop_height=.inf"), ("drop_height", "finite")),
    Bad("rest-knots-long", _preset("task.params.N=5", "task.params.rest_knots=4"), ("N >= 6",)),
    Bad("eps-empty", _preset("recipe.params.eps=[]"), ("recipe.params.eps", "non-empty")),
    Bad("eps-negative", _preset("recipe.params.eps=-1"), ("recipe.params.eps", "> 0", "-1")),
    Bad("eps-zero", _preset("recipe.params.eps=0"), ("recipe.params.eps", "> 0", "got 0")),
    Bad("eps-inf", _preset("recipe.params.eps=.inf"), ("recipe.params.eps", "finite", "inf")),
    Bad("eps-nan-in-list", _preset("recipe.params.eps=[1.0e-2, .nan]"), ("eps", "nan")),
    Bad("eps-bool", _preset("recipe.params.eps=true"), ("recipe.params.eps", "True")),
    Bad(
        "hier-eps-empty",
        _preset("recipe={kind: hierarchical, params: {full_eps: []}}"),
        ("recipe.params.full_eps", "non-empty"),
    ),
    Bad(
        "hier-smoothing-nan",
        _preset("recipe={kind: hierarchical, params: {smoothing: .nan}}"),
        ("recipe.params.smoothing", "nan"),
    ),
    Bad(
        "discovery-no-stages",
        _preset("recipe={kind: discovery, params: {stages: []}}"),
        ("recipe.params.stages", "at least 1"),
    ),
    Bad(
        "discovery-refine-inf",
        _preset("recipe={kind: discovery, params: {refine_h: .inf}}"),
        ("recipe.params.refine_h", "finite"),
    ),
    Bad(
        "discovery-refine-long",
        _preset("recipe={kind: discovery, params: {refine_h: 10.0}}"),
        ("refine_h", "longer than"),
    ),
    Bad(
        "solver-tol-inf",
        _preset("recipe.params.solver={kind: ipopt, params: {tol: .inf}}"),
        ("solver.params.tol", "finite"),
    ),
    Bad("ground-nan", _preset("terrain.params.ground_height=.nan"), ("ground_height", "nan")),
    Bad("ground-inf", _preset("terrain.params.ground_height=-.inf"), ("ground_height", "-inf")),
    Bad(
        "step-height-inf",
        _preset("terrain={kind: step, params: {height: .inf}}"),
        ("terrain.params.height", "finite"),
    ),
    Bad(
        "step-edge-margin-inf",
        _preset("terrain={kind: step, params: {edge_margin: .inf}}"),
        ("terrain.params.edge_margin", "finite"),
    ),
    Bad(
        "step-edge-x-nan",
        _preset("terrain={kind: step, params: {edge_x: .nan}}"),
        ("terrain.params.edge_x", "nan"),
    ),
    Bad(
        "box-nan-corner",
        _preset("terrain={kind: boxes, params: {boxes: [{min: [.nan, 0, 0], max: [1, 1, 1]}]}}"),
        ("terrain.params.boxes[0].min", "finite"),
    ),
    Bad(
        "box-inverted",
        _preset("terrain={kind: boxes, params: {boxes: [{min: [1, 0, 0], max: [0, 1, 1]}]}}"),
        ("terrain.params.boxes[0]", "below max"),
    ),
    Bad("effort-inf", _preset("robot.params.effort_limits={hfe: .inf}"), ("hfe", "finite")),
    Bad("effort-zero", _preset("robot.params.effort_limits={hfe: 0}"), ("hfe", "greater than 0")),
    Bad("velocity-nan", _preset("robot.params.velocity_limits={kfe: .nan}"), ("kfe", "nan")),
    Bad(
        "effort-unknown-joint",
        _preset("robot.params.effort_limits={ankle: 10}"),
        ("robot.params.effort_limits", "'ankle'", "hfe"),
    ),
    Bad("friction-inf", _preset("robot.params.friction=.inf"), ("robot.params.friction", "inf")),
    Bad("friction-negative", _preset("robot.params.friction=-0.5"), ("friction", "greater than")),
    Bad("set-yaml-syntax", _preset("task.params.goal_height=[1,"), ("--set", ":1:", "YAML")),
    Bad(
        "set-duplicate-key",
        _preset("terrain={kind: flat, kind: step}"),
        ("--set terrain", "duplicate key 'kind'"),
    ),
    Bad("set-no-equals", _preset("task.params.N"), ("--set", "dotted.key=value")),
    Bad("set-empty-part", _preset("task..N=3"), ("--set", "empty part")),
    Bad("set-unknown-key", _preset("tsk.params.N=3"), ("tsk", "unknown key", "task")),
    Bad("set-into-scalar", _preset("task.params.N.x=3"), ("'N' is not a mapping",)),
    Bad("set-no-pipeline", _preset("pipeline.0.name=x"), ("pipeline", "no 'pipeline'")),
    Bad("set-bad-index", _preset("task.params.0=3"), ("task.params.0", "unknown key")),
    Bad("recipe-param-unknown", _preset("recipe.params.foo=1"), ("recipe.params.foo", "eps")),
    Bad(
        "recipe-flag-param-unknown",
        ("plan", "hyl-jump", "--quiet", "--recipe", "hierarchical", "--set", "recipe.params.eps=1"),
        ("recipe.params.eps", "unknown key", "full_eps"),
    ),
    Bad(
        "recipe-flag-with-pipeline",
        ("plan", "hyl-jump-polish", "--quiet", "--recipe", "single"),
        ("--recipe", "pipeline"),
    ),
    Bad(
        "recipe-flag-note",
        ("plan", "hyl-step10", "--quiet", "--recipe", "single", "--set", "task.params.N=100000"),
        ("task.params.N", "limit"),
    ),
    Bad("recipe-flag-unknown", ("plan", "hyl-jump", "--quiet", "--recipe", "nosuch"), ("nosuch",)),
    # robots given by files (the ``urdf`` kind)
    Bad("urdf-missing", _plan("hyl-jump", *_robot(f"{D}/missing.urdf", META)), ("missing.urdf",)),
    Bad("urdf-empty", _plan("hyl-jump", *_robot(f"{D}/empty.urdf", META)), ("empty.urdf", "empty")),
    Bad("urdf-html", _plan("hyl-jump", *_robot(f"{D}/html.urdf", META)), ("html.urdf", "<html>")),
    Bad(
        "urdf-truncated",
        _plan("hyl-jump", *_robot(f"{D}/truncated.urdf", META)),
        ("truncated.urdf:1:", "not a URDF"),
    ),
    Bad(
        "urdf-folder", _plan("hyl-jump", *_robot(f"{D}/dir.urdf", META)), ("dir.urdf", "not a file")
    ),
    Bad(
        "urdf-effort-inf",
        _plan("hyl-jump", *_robot(f"{D}/inf.urdf", META)),
        ("inf.urdf", "effort value (inf)"),
    ),
    Bad(
        "urdf-broken-tree",
        _plan("hyl-jump", *_robot(f"{D}/tree.urdf", META)),
        ("tree.urdf", "child link"),
    ),
    Bad(
        "urdf-no-params",
        ("plan", "hyl-jump", "--quiet", "--set", "robot={kind: urdf}"),
        ("robot.params.urdf", "missing"),
    ),
    Bad("meta-missing", _plan("hyl-jump", *_robot(URDF, f"{D}/missing.yaml")), ("missing.yaml",)),
    Bad(
        "meta-empty", _plan("hyl-jump", *_robot(URDF, f"{D}/empty.yaml")), ("empty.yaml", "mapping")
    ),
    Bad(
        "meta-no-contact-frames",
        _plan("hyl-jump", *_robot(URDF, f"{D}/m_nocf.yaml")),
        ("m_nocf.yaml", "contact_frames", "at least 1"),
    ),
    Bad(
        "meta-no-such-frame",
        _plan("hyl-jump", *_robot(URDF, f"{D}/m_toe.yaml")),
        ("m_toe.yaml", "frame 'toe'", "foot"),
    ),
    Bad(
        "meta-friction-inf",
        _plan("hyl-jump", *_robot(URDF, f"{D}/m_finf.yaml")),
        ("m_finf.yaml", "friction", "finite"),
    ),
    Bad(
        "meta-duplicate-key",
        _plan("hyl-jump", *_robot(URDF, f"{D}/m_dup.yaml")),
        ("m_dup.yaml:", "duplicate key 'friction'"),
    ),
    Bad(
        "meta-unknown-key",
        _plan("hyl-jump", *_robot(URDF, f"{D}/m_key.yaml")),
        ("m_key.yaml", "colour", "unknown key"),
    ),
    Bad(
        "meta-unknown-joint",
        _plan("hyl-jump", *_robot(URDF, f"{D}/m_joint.yaml")),
        ("m_joint.yaml", "actuated_joints", "'ankle'"),
    ),
    Bad(
        "meta-nominal-joint",
        _plan("hyl-jump", *_robot(URDF, f"{D}/m_nominal.yaml")),
        ("m_nominal.yaml", "nominal_joints", "'hip'"),
    ),
    Bad(
        "meta-yaml-syntax",
        _plan("hyl-jump", *_robot(URDF, f"{D}/m_syntax.yaml")),
        ("m_syntax.yaml:", "invalid YAML"),
    ),
    Bad(
        "meta-foot-radius-negative",
        _plan("hyl-jump", *_robot(URDF, f"{D}/m_radius.yaml")),
        ("m_radius.yaml", "foot_radius"),
    ),
    Bad(
        "meta-gain-nan",
        _plan("hyl-jump", *_robot(URDF, f"{D}/m_gain.yaml")),
        ("m_gain.yaml", "pd_gains", "nan"),
    ),
    Bad("meta-list", _plan("hyl-jump", *_robot(URDF, f"{D}/list.yaml")), ("list.yaml", "mapping")),
    # output paths
    Bad("out-empty", ("plan", "hyl-jump", "--quiet", "--out", ""), ("--out", "empty")),
    Bad(
        "out-file", ("plan", "hyl-jump", "--quiet", "--out", f"{D}/a_file"), ("--out", "is a file")
    ),
    Bad(
        "out-under-file",
        ("plan", "hyl-jump", "--quiet", "--out", f"{D}/a_file/sub"),
        ("--out", "lies under", "a_file"),
    ),
    Bad(
        "out-not-writable",
        ("plan", "hyl-jump", "--quiet", "--out", "{unwritable}"),
        ("--out", "cannot"),
    ),
    Bad(
        "out-foreign-folder",
        ("plan", "hyl-jump", "--quiet", "--out", f"{D}/foreign"),
        ("--out", "no cimp result"),
    ),
    Bad("out-cwd", ("plan", "hyl-jump", "--quiet", "--out", "."), ("--out", "current folder")),
    Bad("out-root", ("plan", "hyl-jump", "--quiet", "--out", "/"), ("--out", "root")),
    # damaged results and the other commands
    Bad("check-missing", ("check", f"{D}/nosuch"), ("nosuch",)),
    Bad("check-summary-garbage", ("check", f"{D}/r_garbage"), ("damaged result", "not valid JSON")),
    Bad("check-hash-mismatch", ("check", f"{D}/r_hash"), ("damaged result", "plan.json", "sha256")),
    Bad(
        "check-listed-missing",
        ("check", f"{D}/r_gone"),
        ("damaged result", "model.urdf", "missing"),
    ),
    Bad("check-listed-outside", ("check", f"{D}/r_outside"), ("damaged result", "../x")),
    Bad("simulate-missing", ("simulate", f"{D}/nosuch", "--no-gif"), ("nosuch",)),
    Bad("robot-unknown", ("robot", "nosuch"), ("robot.kind", "nosuch", "hyl")),
    Bad("plugins-unknown-group", ("plugins", "--group", "nosuch"), ("group", "nosuch", "solvers")),
    Bad("baseline-bad-config", ("baseline", "hyl-jump", "--set", "task.params.h=.inf"), ("h",)),
    Bad("bench-repeats", ("bench", "table1", "--out", f"{D}/b", "--repeats", "0"), ("--repeats",)),
    Bad("bench-task", ("bench", "table1", "--out", f"{D}/b", "--tasks", "x"), ("--tasks", "jump")),
    Bad("bench-out-file", ("bench", "table1", "--out", f"{D}/a_file"), ("--out", "is a file")),
    Bad("speed-sizes", ("bench", "speed", "--out", f"{D}/s", "--sizes", "0"), ("--sizes",)),
    Bad(
        "speed-compiled-sizes",
        ("bench", "speed", "--out", f"{D}/s", "--sizes", "25", "--compiled-sizes", "30"),
        ("--compiled-sizes", "among --sizes", "25"),
    ),
    Bad(
        "speed-reference-repeats",
        ("bench", "speed", "--out", f"{D}/s", "--reference-repeats", "-1"),
        ("--reference-repeats",),
    ),
    Bad("speed-out-file", ("bench", "speed", "--out", f"{D}/a_file"), ("--out", "is a file")),
]

FILES = {
    "empty.yaml": "",
    "comment.yaml": "# only a comment\n\n# and another\n",
    "zero.yaml": "0\n",
    "false.yaml": "false\n",
    "list.yaml": "[]\n",
    "emptymap.yaml": "{}\n",
    "string.yaml": "hello\n",
    "seq.yaml": "- task: {kind: jump}\n",
    "dup_top.yaml": "task:\n  kind: jump\nterrain: {kind: flat}\ntask:\n  kind: jump\n",
    "dup_nested.yaml": "task:\n  kind: jump\n  params:\n    N: 20\n    N: 30\n",
    "unclosed.yaml": "task: {kind: jump\n",
    "tab.yaml": "task:\n\tkind: jump\n",
    "indent.yaml": "task:\n  kind: jump\n params: {}\n",
    "python_tag.yaml": "task: !!python/object/apply:os.system ['echo pwned']\n",
    "bad.toml": "[task\nkind = 'jump'\n",
    "dup.toml": "[task]\nkind = 'jump'\nkind = 'jump'\n",
    "empty.toml": "",
    "typo.yaml": "terain: {kind: flat}\n",
    "pipeline_empty.yaml": "pipeline: []\n",
    "phase_name.yaml": "pipeline:\n- {name: ../../evil}\n",
    "phase_h.yaml": "pipeline:\n- {name: full, h: .inf}\n",
    "phase_n.yaml": "pipeline:\n- {name: full, N: 0}\n",
    "both.yaml": "recipe: {kind: single}\npipeline:\n- {name: a}\n",
    "bomb.yaml": "a: &a [x, x, x, x, x, x, x, x, x, x]\n"
    "b: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a, *a]\n"
    "c: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b, *b]\n"
    "d: &d [*c, *c, *c, *c, *c, *c, *c, *c, *c, *c]\n"
    "e: [*d, *d, *d, *d, *d, *d, *d, *d, *d, *d]\n",
    "task_scalar.yaml": "task: 5\n",
    "stairs.yaml": "terrain: {kind: stairs}\n",
    "empty.urdf": "",
    "html.urdf": "<html><body>not found</body></html>\n",
    "truncated.urdf": '<robot name="x"><link name="a"/>',
    "a_file": "a file, not a folder\n",
}


def _meta(**replace) -> str:
    text = META.read_text()
    for old, new in replace.items():
        assert old in text
        text = text.replace(old, new)
    return text


@pytest.fixture(scope="module")
def bad_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("bad")
    for name, text in FILES.items():
        (d / name).write_text(text)
    (d / "binary.yaml").write_bytes(b"\xff\xfe\x00task: {kind: jump}\n")
    (d / "conf.d").mkdir()
    (d / "dir.urdf").mkdir()
    urdf = URDF.read_text()
    (d / "inf.urdf").write_text(urdf.replace('effort="150.0"', 'effort="inf"'))
    (d / "tree.urdf").write_text(urdf.replace('<link name="foot">', '<link name="toe">'))
    metas = {
        "m_nocf.yaml": _meta(**{"contact_frames: [foot]": "contact_frames: []"}),
        "m_toe.yaml": _meta(**{"contact_frames: [foot]": "contact_frames: [toe]"}),
        "m_finf.yaml": _meta(**{"friction: 0.8 ": "friction: .inf"}),
        "m_dup.yaml": _meta() + "friction: 0.5\n",
        "m_key.yaml": _meta() + "colour: red\n",
        "m_joint.yaml": _meta(**{"actuated_joints: [hfe, kfe]": "actuated_joints: [hfe, ankle]"}),
        "m_nominal.yaml": _meta(**{"{hfe: 0.6, kfe: -1.5}": "{hip: 0.6, kfe: -1.5}"}),
        "m_syntax.yaml": _meta(**{"name: hyl": "name: [hyl"}),
        "m_radius.yaml": _meta(**{"foot_radius: 0.02185": "foot_radius: -1"}),
        "m_gain.yaml": _meta(**{"hfe: [300.0, 10.0]": "hfe: [.nan, 10.0]"}),
    }
    for name, text in metas.items():
        (d / name).write_text(text)
    (d / "foreign").mkdir()
    (d / "foreign" / "thesis.tex").write_text("months of work\n")
    # damaged results: a listed file changed, missing, outside; a garbage summary
    for name in ("r_garbage", "r_hash", "r_gone", "r_outside"):
        (d / name).mkdir()
        (d / name / "plan.json").write_text("{}")
    (d / "r_garbage" / "summary.json").write_text("{")
    files = {"plan.json": "0" * 64}
    (d / "r_hash" / "summary.json").write_text(json.dumps({"files": files}))
    (d / "r_gone" / "summary.json").write_text(json.dumps({"files": {"model.urdf": "0" * 64}}))
    (d / "r_outside" / "summary.json").write_text(json.dumps({"files": {"../x": "0" * 64}}))
    return d


def _unwritable(d: Path) -> str:
    if os.geteuid() == 0:  # root writes everywhere but in read-only kernel file systems
        return "/sys/cimp-out/result"
    ro = d / "readonly"
    ro.mkdir(exist_ok=True)
    ro.chmod(0o500)
    return str(ro / "result")


def _args(case: Bad, d: Path) -> list[str]:
    return [
        a.replace("{d}", str(d)).replace("{unwritable}", _unwritable(d))
        if isinstance(a, str)
        else str(a)
        for a in map(str, case.args)
    ]


#: Runs catalogue entries fast: it imports cimp.cli and the libraries every run loads once,
#: then forks one child process per entry, which runs ``cimp.cli.main(argv)`` exactly as
#: ``python -m cimp.cli`` does (an uncaught exception prints its traceback, exit 1) with
#: its stdout and stderr (file descriptors 1 and 2, so C libraries' output is caught too)
#: in files. Each entry is a separate process; only the interpreter start-up and the
#: imports are shared.
FORK_RUNNER = r"""
import json, os, sys, time, traceback
import contextlib, io
import casadi, numpy, pinocchio, pydantic, yaml
import cimp.cli, cimp.run, cimp.analysis.check
from cimp.core import registry
for entry in registry.entries():
    with contextlib.suppress(Exception):
        entry.load()
with contextlib.redirect_stderr(io.StringIO()):  # one refused run loads what all need
    cimp.cli.main(["plan", "hyl-jump", "--quiet", "--set", "task.params.h=.inf"])
cases, folder, result = json.load(open(sys.argv[1])), sys.argv[2], sys.argv[3]
done = {}
for cid, argv, cwd in cases:
    t0 = time.perf_counter()
    pid = os.fork()
    if pid == 0:
        code = 1
        try:
            os.chdir(cwd)
            for fd, ext in ((1, "out"), (2, "err")):
                f = os.open(os.path.join(folder, f"{cid}.{ext}"), os.O_WRONLY | os.O_CREAT, 0o644)
                os.dup2(f, fd)
            try:
                code = cimp.cli.main(argv)
            except SystemExit as exc:
                if exc.code is None or isinstance(exc.code, int):
                    code = exc.code or 0
                else:
                    print(exc.code, file=sys.stderr)
            except BaseException:
                traceback.print_exc()
            sys.stdout.flush()
            sys.stderr.flush()
        finally:
            os._exit(code if isinstance(code, int) else 1)
    _, status = os.waitpid(pid, 0)
    done[cid] = [os.waitstatus_to_exitcode(status), time.perf_counter() - t0]
json.dump(done, open(result, "w"))
"""


@pytest.fixture(scope="module")
def catalogue(bad_dir, tmp_path_factory):
    """Every catalogue entry run once, each in its own process (:data:`FORK_RUNNER`):
    id -> (returncode, stdout, stderr)."""
    work = tmp_path_factory.mktemp("runs")
    cases = [[c.id, _args(c, bad_dir), str(bad_dir)] for c in CATALOGUE]
    cases += [[f"ok:{' '.join(argv)}", argv, str(bad_dir)] for argv in FINE]
    (work / "cases.json").write_text(json.dumps(cases))
    r = subprocess.run(
        [sys.executable, "-c", FORK_RUNNER, work / "cases.json", work, work / "result.json"],
        env=_env(),
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr
    done = json.loads((work / "result.json").read_text())
    return {
        cid: (code, (work / f"{cid}.out").read_text(), (work / f"{cid}.err").read_text())
        for cid, (code, _) in done.items()
    }


#: commands that must succeed (exit 0), run the same way
FINE = [
    ["robot", "hyl"],
    ["plugins"],
    ["plugins", "--group", "solvers", "--json"],
    ["schema"],
    ["presets"],
    ["baseline", "hyl-jump", "--no-toppra", "--json"],
]


@pytest.mark.parametrize("argv", FINE, ids=" ".join)
def test_informational_commands_succeed(argv, catalogue):
    code, out, err = catalogue[f"ok:{' '.join(argv)}"]
    assert code == 0 and out.strip() and "Traceback" not in err, (code, err)


def test_catalogue_is_large_and_unique():
    ids = [c.id for c in CATALOGUE]
    assert len(ids) >= 100 and len(set(ids)) == len(ids)


@pytest.mark.parametrize("case", CATALOGUE, ids=lambda c: c.id)
def test_bad_input_is_refused_in_one_line(case, catalogue):
    code, out, err = catalogue[case.id]
    _assert_refused(case, code, out, err)


def _assert_refused(case, code, out, err):
    err = err.strip()
    assert code == 2, (code, out[-500:], err[-2000:])
    assert "Traceback" not in err and "\n" not in err, err
    assert err.startswith("cimp: error: "), err
    for fragment in case.expect:
        assert fragment in err, (fragment, err)
    assert "status:" not in out  # refused before any solve


#: entries also run the plain way, ``python -m cimp.cli`` from a fresh interpreter
COLD = ["duplicate-top-key", "h-inf", "urdf-html", "out-under-file"]


@pytest.mark.parametrize("cid", COLD)
def test_bad_input_from_a_fresh_interpreter(cid, bad_dir):
    case = next(c for c in CATALOGUE if c.id == cid)
    r = cli(*_args(case, bad_dir), cwd=bad_dir, timeout=120)
    _assert_refused(case, r.returncode, r.stdout, r.stderr)


def test_huge_horizon_is_refused_fast(bad_dir):
    """N = 100000 is refused from its estimate, not after building: the whole command takes
    under 5 s of CPU time (CPU, not wall time, since the machine running the tests may be
    shared; the wall time is bounded by the timeout)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    r = cli("plan", "hyl-jump", "--quiet", "--set", "task.params.N=100000", timeout=60)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    assert r.returncode == 2 and "1,000,010 variables" in r.stderr, r.stderr
    assert cpu < 5.0, cpu


def test_foreign_folder_is_left_alone(catalogue, bad_dir):
    assert catalogue["out-foreign-folder"][0] == 2
    assert (bad_dir / "foreign" / "thesis.tex").read_text() == "months of work\n"


# -- --recipe keeps or says what it drops ---------------------------------------------------


def test_recipe_flag_keeps_params_of_the_same_kind():
    data, note = with_recipe(load_raw("hyl-step10"), "discovery")
    assert note is None and data["recipe"]["params"] == {"refine_h": 0.005}
    s = load("hyl-step10", recipe="discovery")
    assert [p.name for p in s.pipeline.phases] == ["centroidal", "full", "refined"]


def test_recipe_flag_says_which_params_it_drops():
    data, note = with_recipe(load_raw("hyl-step10"), "single")
    assert data["recipe"] == {"kind": "single"}
    assert "refine_h" in note and "'discovery'" in note and "dropped" in note


def test_set_applies_to_the_new_recipe():
    s = load("hyl-jump", ["recipe.params.eps=1.0e-3"], recipe="single")
    assert s.pipeline.phases[0].relaxation.config.eps == pytest.approx(1e-3)
    s = load("hyl-step10", ["recipe.params.full_eps=1.0e-3"], recipe="hierarchical")
    assert s.pipeline.phases[1].relaxation.config.eps == pytest.approx(1e-3)
    with pytest.raises(ConfigError, match="recipe.params.refine_h: unknown key"):
        load("hyl-jump", ["recipe.params.refine_h=0.005"], recipe="hierarchical")


def test_cli_recipe_note_is_printed(catalogue):
    code, out, _ = catalogue["recipe-flag-note"]
    assert code == 2 and "dropped the config's recipe params (refine_h)" in out


# -- exit codes -------------------------------------------------------------------------


def test_internal_error_asks_for_a_report_and_debug_shows_the_traceback(monkeypatch, capsys):
    import cimp.cli

    def broken(args):
        raise RuntimeError("an invariant broke")

    monkeypatch.setattr(cimp.cli, "_cmd_schema", broken)
    assert cimp.cli.main(["schema"]) == 4
    err = capsys.readouterr().err
    assert "internal error" in err and "report" in err and "--debug" in err
    assert "Traceback" not in err and err.count("\n") == 1
    assert cimp.cli.main(["--debug", "schema"]) == 4
    err = capsys.readouterr().err
    assert "Traceback" in err and "an invariant broke" in err


def test_plan_and_check_exit_1_when_the_plan_fails_the_check(tmp_path):
    """1: the plan exists and fails the check (a penalty at eps 0.1 holds the robot up at
    a distance); ``cimp check`` agrees; ``cimp simulate`` runs it without a traceback."""
    penalty = ["--set", "recipe.params.relaxation=penalty", "--set", "recipe.params.eps=0.1"]
    bad = cli("plan", "hyl-jump", *SHORT, *penalty, "--out", tmp_path / "bad")
    assert bad.returncode == 1, bad.stderr
    assert "check failed" in bad.stderr and "independent check: FAIL" in bad.stdout
    assert json.loads((tmp_path / "bad" / "summary.json").read_text())["result"] == "check_failed"
    check = cli("check", tmp_path / "bad")
    assert check.returncode == 1 and "FAIL" in check.stdout
    sim = cli("simulate", tmp_path / "bad", "--no-gif", "--settle", "0.1", "--ff-scale", "0",
              "--gain-scale", "0", "--out", tmp_path / "sim")  # fmt: skip
    assert sim.returncode in (1, 2) and "Traceback" not in sim.stderr


# -- reproducible, verified, atomic ---------------------------------------------------------


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    """The same short jump planned twice (exit 0 both times)."""
    d = tmp_path_factory.mktemp("repro")
    runs = [cli("plan", "hyl-jump", *SHORT, "--out", d / f"run{i}") for i in (1, 2)]
    for r in runs:
        assert r.returncode == 0, r.stderr
    return d / "run1", d / "run2"


def test_identical_runs_give_byte_identical_plans(two_runs):
    a, b = two_runs
    assert (a / "plan.json").read_bytes() == (b / "plan.json").read_bytes()
    assert (a / "model.urdf").read_bytes() == (b / "model.urdf").read_bytes()
    plan = json.loads((a / "plan.json").read_text())
    assert not any(k.endswith("time") for s in plan["solver"] for k in s)
    summary = json.loads((a / "summary.json").read_text())
    assert summary["solve_time"] > 0 and "solve_time" in summary["phases"][0]


def test_a_goal_out_of_reach_is_noted_and_a_reached_one_is_not(two_runs, tmp_path):
    """The jump's goal is a cost target: a goal at 90 m still gives a valid plan, and
    cimp says how far its apex falls short instead of passing it silently; a failed
    solve's last iterate, which is no plan, gets no note."""
    reached = json.loads((two_runs[0] / "summary.json").read_text())
    assert reached["notes"] == []
    far = ["--set", "task.params.goal_height=90"]
    r = cli("plan", "hyl-jump", *SHORT, *far, "--out", tmp_path / "far")
    assert r.returncode == 0, r.stderr
    summary = json.loads((tmp_path / "far" / "summary.json").read_text())
    apex = summary["metrics"]["apex_trunk_height"]
    assert summary["notes"] == [
        f"the apex ({apex:.3f} m) is {90 - apex:.3f} m below the goal height (90.000 m): "
        "the goal is a cost target, not a constraint, and this is the best trade-off the "
        f"optimizer found (highest standing trunk: "
        f"{summary['metrics']['max_stance_trunk_height']:.3f} m)"
    ]
    assert f"note: {summary['notes'][0]}" in r.stdout.splitlines()
    stopped = cli("plan", "hyl-jump", *SHORT, *far, *STOPPED, "--out", tmp_path / "stopped")
    assert stopped.returncode == 3, stopped.stderr
    failed = json.loads((tmp_path / "stopped" / "summary.json").read_text())
    assert failed["result"] == "solve_failed" and failed["notes"] == []
    assert "note:" not in stopped.stdout


def test_summary_lists_every_file_and_check_verifies_them(two_runs, tmp_path):
    a, _ = two_runs
    summary = json.loads((a / "summary.json").read_text())
    assert set(summary["files"]) == {p.name for p in a.iterdir()} - {"summary.json"}
    assert cli("check", a).returncode == 0
    damaged = tmp_path / "damaged"
    shutil.copytree(a, damaged)
    text = (damaged / "plan.json").read_text()
    (damaged / "plan.json").write_text(text[: len(text) // 2])  # truncated
    r = cli("check", damaged)
    assert r.returncode == 2 and "damaged result: plan.json" in r.stderr
    with pytest.raises(DamagedResultError, match="plan.json does not match"):
        verify_files(damaged / "plan.json")


def _state(folder: Path) -> dict:
    """The verified sha256 list of a result folder (asserting nothing else is in it)."""
    files = verify_files(folder)
    assert files is not None
    assert {p.name for p in folder.iterdir()} == set(files) | {"summary.json"}
    return files


#: where the kills land, in order: before the swap the old result must remain, after it
#: the new one
KILLS = [
    ("lock", "old"),
    ("model.urdf", "old"),
    ("plan.json", "old"),
    ("summary.json", "old"),
    ("swap", "new"),
]


def test_a_kill_leaves_the_old_or_the_new_complete_result(tmp_path):
    """``cimp plan`` killed (``os._exit(9)``, :mod:`cimp.run`'s testing hook) right after each
    of its writes in turn, over a complete two-phase result with a plot: the folder holds
    the old result or the new complete one, never a mix; the run after the kills cleans
    what they left and ends with the failed solve's complete result (exit 3)."""
    out = tmp_path / "result"
    f = ResultFolder(out)  # a complete previous result (its content does not matter)
    for name in ("model.urdf", "plan.json", "phase0_centroidal.json", "plot.png"):
        f.add(name, lambda p, name=name: p.write_text(f"old {name}\n"))
    f.add("summary.json", lambda p: p.write_text(json.dumps({"files": dict(f.files)})))
    f.commit()
    f.release()
    old = _state(out)
    for step, expect in KILLS:
        r = cli("plan", "hyl-jump", *SHORT, *STOPPED, "--out", out, CIMP_FAULT_AFTER=step)
        assert r.returncode == 9, (step, r.returncode, r.stderr)
        files = _state(out)
        if expect == "old":
            assert files == old, step
        else:  # the new single-phase result without a plot: nothing of the old one mixed in
            assert set(files) == {"model.urdf", "plan.json"}, step
    again = cli("plan", "hyl-jump", *SHORT, *STOPPED, "--out", out)
    assert again.returncode == 3, again.stderr  # the solver stopped: exit 3, result written
    assert "solver failed" in again.stderr and "Traceback" not in again.stderr
    assert set(_state(out)) == {"model.urdf", "plan.json"}
    summary = json.loads((out / "summary.json").read_text())
    assert summary["result"] == "solve_failed" and not summary["ok"]
    assert json.loads((out / "plan.json").read_text())["solver"][-1]["status"] == "max_iter"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result"]  # no temp, old or lock


def test_fallback_without_atomic_exchange(tmp_path, monkeypatch):
    """Where renameat2 is missing the previous result is renamed aside first: a kill between
    the two renames leaves nothing at --out (never a mix), the next run cleans up."""
    import cimp.run

    out = tmp_path / "result"

    def write(files, fault=None):
        code = (
            "import sys, cimp.run as r\n"
            "r._exchange = lambda a, b: False\n"
            f"f = r.ResultFolder({str(out)!r})\n"
            f"for name in {files!r}:\n"
            "    f.add(name, lambda p, n=name: p.write_text(n * 3))\n"
            "f.add('summary.json', lambda p: p.write_text(__import__('json').dumps("
            "{'files': f.files})))\n"
            "f.commit(); f.release()\n"
        )
        env = _env(**({"CIMP_FAULT_AFTER": fault} if fault else {}))
        return subprocess.run([sys.executable, "-c", code], env=env, timeout=60)

    assert write(["a.json", "b.json"]).returncode == 0
    assert set(_state(out)) == {"a.json", "b.json"}
    assert write(["c.json"], fault="aside").returncode == 9
    assert not out.exists()  # nothing, and the previous result is still whole aside
    aside = [p for p in tmp_path.iterdir() if ".old-" in p.name]
    assert len(aside) == 1 and set(_state(aside[0])) == {"a.json", "b.json"}
    assert write(["c.json"]).returncode == 0
    assert set(_state(out)) == {"c.json"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result"]
    monkeypatch.setattr(cimp.run, "_exchange", lambda a, b: False)  # in-process: same result
    f = ResultFolder(out)
    f.add("d.json", lambda p: p.write_text("d"))
    f.add("summary.json", lambda p: p.write_text(json.dumps({"files": dict(f.files)})))
    f.commit()
    f.release()
    assert set(_state(out)) == {"d.json"}


def test_a_second_run_into_a_locked_folder_is_refused(tmp_path):
    out = tmp_path / "result"
    holder = ResultFolder(out)
    try:
        r = cli("plan", "hyl-jump", *SHORT, "--out", out)
        assert r.returncode == 2 and "another cimp run" in r.stderr, r.stderr
        assert f"pid {os.getpid()}" in r.stderr and "status:" not in r.stdout
        with pytest.raises(OutputBusyError):
            ResultFolder(out)
    finally:
        holder.release()
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_two_cimp_runs_into_one_folder(tmp_path):
    """Run A is frozen (SIGSTOP) while it holds the lock; run B into the same folder is
    refused with exit 2; A, resumed, completes its result."""
    out = tmp_path / "result"
    lock = tmp_path / ".result.lock"
    args = [sys.executable, "-m", "cimp.cli", "plan", "hyl-jump", *SHORT, *STOPPED]
    a = subprocess.Popen(
        [*args, "--out", str(out)], env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    try:
        deadline = time.monotonic() + 120
        # the pid is written once the lock is held (the file itself exists a moment before)
        while a.poll() is None and time.monotonic() < deadline:
            if lock.exists() and lock.read_text().strip():
                break
            time.sleep(0.01)
        a.send_signal(signal.SIGSTOP)
        assert lock.exists() and a.poll() is None
        b = cli("plan", "hyl-jump", *SHORT, "--out", out)
        assert b.returncode == 2 and "another cimp run" in b.stderr and str(a.pid) in b.stderr
    finally:
        a.send_signal(signal.SIGCONT)
        a.wait(timeout=300)
    assert a.returncode == 3  # the stopped solve: a complete, failed result
    assert set(_state(out)) == {"model.urdf", "plan.json"}


def test_a_closed_stdout_is_not_an_internal_error():
    """`cimp presets | head -0`: the reader is gone before cimp writes; cimp exits 141 (as a
    process killed by SIGPIPE would) without calling it a bug."""
    import os
    import subprocess
    import sys

    r, w = os.pipe()
    os.close(r)
    try:
        proc = subprocess.run(
            [sys.executable, "-m", "cimp.cli", "presets"],
            stdout=w,
            stderr=subprocess.PIPE,
            text=True,
            timeout=120,
            check=False,
        )
    finally:
        os.close(w)
    assert (
        proc.returncode == 141
        and "internal error" not in proc.stderr
        and "Traceback" not in proc.stderr
    )
