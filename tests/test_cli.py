"""The command line (``python -m gspnav figures|montecarlo``), run as a user runs it: a subprocess.

Every failure is one line on stderr, exit code 2 and no traceback, found before anything is
computed or created; SIGINT exits 130 and SIGTERM 143 without leaving a temp file; runs with
different settings write different names; a manifest, written last, holds the sha256 of every
file of its set (a set without it is incomplete).
"""

import hashlib
import json
import os
import re
import signal
import subprocess
import sys
import time

import pytest

from gspnav.base import io

TIMEOUT_S = 300


def _env():
    return {**os.environ, "PYTHONUNBUFFERED": "1"}


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "gspnav", *args], capture_output=True, text=True,
                          timeout=TIMEOUT_S, env=_env(), cwd=cwd)


def _main(capsys, *args):
    """``gspnav.__main__.main(args)`` in this process (what ``python -m gspnav`` runs, minus the
    interpreter's start: ~1-3 s a subprocess), its exit code and output as a subprocess' would be."""
    from gspnav.__main__ import main
    capsys.readouterr()
    try:
        code = main(list(args))
    except SystemExit as exc:                      # --help: argparse exits 0
        code = exc.code
    out = capsys.readouterr()
    return subprocess.CompletedProcess(["python", "-m", "gspnav", *args], code, out.out, out.err)


def _assert_one_line_error(out, option, code=2):
    lines = out.stderr.splitlines()
    assert out.returncode == code, (out.returncode, out.stderr)
    assert "Traceback" not in out.stderr
    assert len(lines) == 1, f"expected one stderr line, got {len(lines)}:\n{out.stderr}"
    assert option in lines[0], f"{option!r} not named in {lines[0]!r}"
    return lines[0]


# ----------------------------------------------------------------------------- bad input
#: (argv before --out, the option the message must name).  ``OUT`` stands for a fresh folder
#: (which must still not exist afterwards: nothing is created when an option is bad).
MC = ["montecarlo", "--quiet", "--no-figures", "--workers", "1"]
EXAMPLE = os.path.join(os.path.dirname(__file__), os.pardir, "data", "flights", "vostochny_sso_telemetry.csv")
OWN = ["own-flight", EXAMPLE]
SITE = '{"name": "V", "latitude_deg": 51.88, "longitude_deg": 128.33, "height_m": 278, "azimuth_deg": 347}'
SLOW = pytest.mark.slow          # these need the package imported (a few seconds each)
BAD = [
    pytest.param(MC + ["--runs", "0"], "--runs", id="runs-zero"),
    pytest.param(MC + ["--runs", "2.5"], "--runs", id="runs-non-integer"),
    pytest.param(MC + ["--runs", "-3"], "--runs", id="runs-negative"),
    pytest.param(MC + ["--runs", "1e3"], "--runs", id="runs-float-notation"),
    pytest.param(MC + ["--runs", "1000001"], "--runs", id="runs-too-many"),
    pytest.param(MC + ["--seed", "-1"], "--seed", id="seed-negative"),
    pytest.param(MC + ["--seed", "1.5"], "--seed", id="seed-non-integer"),
    pytest.param(MC + ["--seed", "99999999999999999999"], "--seed", id="seed-too-large"),
    pytest.param(["montecarlo", "--workers", "0"], "--workers", id="workers-zero"),
    pytest.param(MC + ["--gnss-sigma-r", "1e200", "--gnss-sigma-v", "1"], "--gnss-sigma-r", id="sigma-r-huge"),
    pytest.param(MC + ["--gnss-sigma-r", "-1", "--gnss-sigma-v", "1"], "--gnss-sigma-r", id="sigma-r-negative"),
    pytest.param(MC + ["--gnss-sigma-r", "1", "--gnss-sigma-v", "nan"], "--gnss-sigma-v", id="sigma-v-nan"),
    pytest.param(MC + ["--gnss-sigma-r", "1", "--gnss-sigma-v", "inf"], "--gnss-sigma-v", id="sigma-v-inf"),
    pytest.param(MC + ["--gnss-sigma-r", "1", "--gnss-sigma-v", "1e5"], "--gnss-sigma-v", id="sigma-v-huge"),
    pytest.param(MC + ["--t-correction", "inf"], "--t-correction", id="t-correction-inf"),
    pytest.param(MC + ["--t-correction", "0"], "--t-correction", id="t-correction-zero"),
    pytest.param(MC + ["--t-correction", "-5"], "--t-correction", id="t-correction-negative"),
    pytest.param(MC + ["--t-correction", "5000"], "--t-correction", id="t-correction-after-flight", marks=SLOW),
    pytest.param(MC + ["--t-correction", "0.5"], "--t-correction", id="t-correction-before-first-update",
                 marks=SLOW),
    pytest.param(MC + ["--scenario", "bogus"], "--scenario", id="scenario-unknown", marks=SLOW),
    pytest.param(MC + ["--variant", "bogus"], "--variant", id="variant-unknown", marks=SLOW),
    pytest.param(MC + ["--bogus"], "--bogus", id="unknown-option"),
    pytest.param(MC + ["--chunk", "0"], "--chunk", id="chunk-zero"),
    pytest.param(MC + ["--chunk", "2.5"], "--chunk", id="chunk-non-integer"),
    pytest.param(MC + ["--chunk", "100001"], "--chunk", id="chunk-too-large"),
    pytest.param(MC + ["--campaign", "--max-chunks", "-1"], "--max-chunks", id="max-chunks-negative"),
    pytest.param(MC + ["--max-chunks", "2"], "--max-chunks", id="max-chunks-without-campaign", marks=SLOW),
    pytest.param(["montecarlo", "--quiet", "--scheduler", "nonsense"], "--scheduler", id="scheduler-no-port",
                 marks=SLOW),
    pytest.param(["montecarlo", "--quiet", "--scheduler", "tcp://127.0.0.1:99999"], "--scheduler",
                 id="scheduler-port-range", marks=SLOW),
    pytest.param(["montecarlo", "--quiet", "--scheduler", "ftp://h:1"], "--scheduler", id="scheduler-protocol",
                 marks=SLOW),
    pytest.param(MC + ["--scheduler", "tcp://127.0.0.1:8786"], "--workers", id="scheduler-with-workers", marks=SLOW),
    pytest.param(["montecarlo", "--scheduler", "tcp://10.255.255.1:8786"], "--scheduler", id="scheduler-plain-remote"),
    pytest.param(["montecarlo", "--scheduler", "0.0.0.0:8786"], "--scheduler", id="scheduler-plain-any"),
    pytest.param(["montecarlo", "--scheduler", "tls://127.0.0.1:1"], "--scheduler", id="scheduler-tls-no-credentials"),
    pytest.param(["montecarlo", "--tls-cert", "c.pem"], "--tls-cert", id="tls-without-scheduler"),
    pytest.param(["montecarlo", "--insecure-scheduler"], "--insecure-scheduler", id="insecure-without-scheduler"),
    pytest.param(["montecarlo", "--scheduler", "tls://127.0.0.1:1", "--insecure-scheduler"], "--insecure-scheduler",
                 id="insecure-with-tls"),
    pytest.param(["montecarlo", "--scheduler", "tls://127.0.0.1:1", "--tls-cert", "c.pem"],
                 "--tls-ca-file, --tls-cert, --tls-key: give all three", id="tls-partial"),
    pytest.param(["montecarlo", "--scheduler", "tls://127.0.0.1:1", "--tls-ca-file", "no-ca.pem", "--tls-cert",
                  "no.pem", "--tls-key", "no-key.pem"], "--tls-ca-file: must be an existing PEM file",
                 id="tls-missing-file"),
    pytest.param(MC + ["--sweep", "bogus=1,2"], "--sweep", id="sweep-unknown-name"),
    pytest.param(MC + ["--sweep", "t-correction"], "--sweep", id="sweep-no-values"),
    pytest.param(MC + ["--sweep", "t-correction=250,250"], "--sweep", id="sweep-repeated-value"),
    pytest.param(MC + ["--sweep", "t-correction=250,,300"], "--sweep", id="sweep-empty-value"),
    pytest.param(MC + ["--sweep", "t-correction=250,9000"], "--sweep", id="sweep-t-after-flight", marks=SLOW),
    pytest.param(MC + ["--sweep", "t-correction=250,abc"], "--sweep", id="sweep-t-not-a-number", marks=SLOW),
    pytest.param(MC + ["--sweep", "scenario=all,bogus"], "--sweep", id="sweep-scenario-unknown", marks=SLOW),
    pytest.param(MC + ["--sweep", "gnss-sigma=5"], "--sweep", id="sweep-gnss-sigma-not-a-pair", marks=SLOW),
    pytest.param(MC + ["--sweep", "gnss-sigma=5:0"], "--sweep", id="sweep-gnss-sigma-zero", marks=SLOW),
    pytest.param(MC + ["--sweep", "t-correction=250,300", "--t-correction", "280"], "--t-correction",
                 id="sweep-and-its-own-option", marks=SLOW),
    pytest.param(MC + ["--sweep", "gnss-sigma=5:0.05", "--gnss-sigma-r", "1", "--gnss-sigma-v", "1"],
                 "--gnss-sigma-r", id="sweep-gnss-and-its-options", marks=SLOW),
    pytest.param(["figures", "--dpi", "inf"], "--dpi", id="dpi-inf"),
    pytest.param(["figures", "--dpi", "nan"], "--dpi", id="dpi-nan"),
    pytest.param(["figures", "--dpi", "0"], "--dpi", id="dpi-zero"),
    pytest.param(["figures", "--dpi", "-72"], "--dpi", id="dpi-negative"),
    pytest.param(["figures", "--dpi", "1e9"], "--dpi", id="dpi-huge"),
    pytest.param(["figures", "--dpi", "abc"], "--dpi", id="dpi-not-a-number"),
    pytest.param(MC + ["--dpi", "0"], "--dpi", id="montecarlo-dpi-zero"),
    pytest.param(MC + ["--dpi", "nan"], "--dpi", id="montecarlo-dpi-nan"),
    pytest.param(MC + ["--campaign", "--dpi", "5000"], "--dpi", id="campaign-dpi-huge"),
    pytest.param(["figures", "--only", "no.such"], "--only", id="figures-unknown-entry", marks=SLOW),
    # time in seconds, your own flight (issue 26, items 3 and 4)
    pytest.param(MC + ["--update-interval", "0"], "--update-interval", id="update-interval-zero"),
    pytest.param(MC + ["--update-interval", "nan"], "--update-interval", id="update-interval-nan"),
    pytest.param(MC + ["--update-interval", "1e5"], "--update-interval", id="update-interval-huge"),
    pytest.param(MC + ["--update-interval", "1.0"], "--update-interval: must be a whole number of the flight's steps "
                 "dt = 0.06 s", id="update-interval-not-whole-steps", marks=SLOW),
    pytest.param(MC + ["--update-interval", "600"], "--update-interval: longer than the flight",
                 id="update-interval-longer-than-the-flight", marks=SLOW),
    pytest.param(MC + ["--flight", "no-such.csv"], "--flight: no-such.csv", id="flight-missing", marks=SLOW),
    pytest.param(MC + ["--campaign", "--flight", "no-such.csv"], "--flight: no-such.csv", id="campaign-flight-missing",
                 marks=SLOW),
    pytest.param(OWN + ["--update-interval", "-1"], "--update-interval", id="own-update-interval-negative"),
    pytest.param(OWN + ["--update-interval", "0.5"], "--update-interval: must be a whole number", marks=SLOW,
                 id="own-update-interval-not-whole-steps"),
    pytest.param(OWN + ["--t-correction", "nan"], "--t-correction", id="own-t-correction-nan"),
    pytest.param(OWN + ["--t-correction", "600"], "--t-correction: must lie in (0.96, 519.24) s", marks=SLOW,
                 id="own-t-correction-after-the-flight"),
    pytest.param(OWN + ["--t-correction", "0.5"], "--t-correction: must lie in", marks=SLOW,
                 id="own-t-correction-before-the-first-update"),
    pytest.param(OWN + ["--dpi", "0"], "--dpi", id="own-dpi-zero"),
    pytest.param(OWN + ["--site", "{"], "--site: not JSON", id="own-site-not-json", marks=SLOW),
    pytest.param(OWN + ["--site", "[1, 2]"], "--site: must be an object", id="own-site-not-an-object", marks=SLOW),
    pytest.param(OWN + ["--site", '{"name": "x"}'], "--site: latitude_deg: required field missing",
                 id="own-site-incomplete", marks=SLOW),
    pytest.param(OWN + ["--site", SITE.replace("51.88", "95")], "--site: latitude_deg:", id="own-site-out-of-range",
                 marks=SLOW),
    pytest.param(OWN + ["--site", SITE, "--json", EXAMPLE[:-3] + "json"], "--site: given both as the argument and in",
                 id="own-site-given-twice", marks=SLOW),
    pytest.param(["own-flight", "no-such.csv"], "no-such.csv: row -, field '-': cannot read the file",
                 id="own-csv-missing", marks=SLOW),
    pytest.param(["own-flight"], "FILE.csv", id="own-csv-not-given"),
    pytest.param(OWN + ["--plausibility", "max_wdot_mps2"], "--plausibility", id="own-plausibility-not-a-pair"),
    pytest.param(OWN + ["--plausibility", "max_wdot_mps2=nan"], "--plausibility", id="own-plausibility-nan"),
    pytest.param(OWN + ["--plausibility", "=5"], "--plausibility", id="own-plausibility-no-key"),
    pytest.param(OWN + ["--plausibility", "bogus=1"], "--plausibility: unknown keys ['bogus']",
                 id="own-plausibility-unknown-key", marks=SLOW),
    pytest.param(OWN + ["--plausibility", "min_end_height_above_pad_m=1e9"],
                 "(unusual data: --plausibility min_end_height_above_pad_m=...)", id="own-implausible-names-the-option",
                 marks=SLOW),
    pytest.param(MC + ["--plausibility", "max_wdot_mps2=200"], "--plausibility: only with --flight",
                 id="plausibility-without-flight", marks=SLOW),
    pytest.param(MC + ["--flight", EXAMPLE, "--plausibility", "min_end_height_above_pad_m=1e9"],
                 "--flight: ", id="flight-implausible", marks=SLOW),
    pytest.param(MC + ["--gnss-sigma-r", "1e-9", "--gnss-sigma-v", "1"], "--gnss-sigma-r: must be 0 (no GNSS noise) or "
                 "at least 1e-06", id="sigma-r-below-what-r-resolves", marks=SLOW),
    pytest.param(MC + ["--sweep", "gnss-sigma=1:1e-300"], "--sweep: gnss-sigma values must be R:V with 1e-06 <= R",
                 id="sweep-gnss-sigma-below-what-r-resolves", marks=SLOW),
]


@pytest.mark.parametrize("argv, option", BAD)
def test_bad_option_is_one_line_exit_2_and_creates_nothing(tmp_path, capsys, argv, option):
    out_dir = tmp_path / "new" / "out"
    line = _assert_one_line_error(_main(capsys, *argv, "--out", str(out_dir)), option)
    assert line.startswith("python -m gspnav")
    assert not (tmp_path / "new").exists(), "the output folder is created only once every option is good"


#: The same, run as a user runs it (a subprocess): a cheap check, one after the package's import
#: (a warning printed by an import would make a second line), one of the figure registry.
AS_A_USER = ["runs-zero", "t-correction-after-flight", "figures-unknown-entry"]


@pytest.mark.slow
@pytest.mark.parametrize("argv, option", [p for p in BAD if p.id in AS_A_USER],
                         ids=[p.id for p in BAD if p.id in AS_A_USER])
def test_bad_option_in_a_subprocess_is_one_line_exit_2(tmp_path, argv, option):
    out_dir = tmp_path / "new" / "out"
    line = _assert_one_line_error(_cli(*argv, "--out", str(out_dir)), option)
    assert line.startswith("python -m gspnav")
    assert not (tmp_path / "new").exists()


def test_plain_remote_scheduler_is_refused_with_the_reason_before_connecting(tmp_path, capsys, monkeypatch):
    """10.255.255.1 is routed nowhere: a connection attempt would hang; every one fails the test."""
    import socket

    def refuse(*args, **kwargs):
        raise AssertionError("a connection was attempted")
    for name in ("connect", "connect_ex"):
        monkeypatch.setattr(socket.socket, name, refuse)
    monkeypatch.setattr(socket, "create_connection", refuse)
    line = _assert_one_line_error(_main(capsys, "montecarlo", "--scheduler", "tcp://10.255.255.1:8786", "--out",
                                        str(tmp_path / "out")), "--scheduler")
    for words in ("refused the plain tcp:// address 'tcp://10.255.255.1:8786'", "anyone who can reach that "
                  "scheduler can run code on its workers", "use tls://10.255.255.1:8786 with --tls-ca-file, "
                  "--tls-cert and --tls-key", "python -m gspnav certs DIR", "--insecure-scheduler"):
        assert words in line, words
    assert not (tmp_path / "out").exists()


def test_certs_writes_a_set_and_prints_the_commands(tmp_path, capsys):
    import shlex
    out = _main(capsys, "certs", str(tmp_path / "c"), "--host", "10.0.0.5", "--port", "8790", "--days", "30",
                "--key-type", "rsa")
    assert out.returncode == 0 and out.stderr == ""
    assert sorted(p.name for p in (tmp_path / "c").iterdir()) == [
        "ca.pem", "client-key.pem", "client.pem", "scheduler-key.pem", "scheduler.pem", "worker-key.pem", "worker.pem"]
    assert "RSA 2048 keys, valid 30 days" in out.stdout
    argv = [shlex.split(line) for line in out.stdout.splitlines() if line.startswith("    ")]
    assert [a[1] for a in argv] == ["scheduler", "worker", "-m"] and "tls://10.0.0.5:8790" in argv[1]
    assert argv[2][2:6] == ["gspnav", "montecarlo", "--scheduler", "tls://10.0.0.5:8790"]
    assert argv[2][-1] == str(tmp_path / "c" / "client-key.pem")
    again = _main(capsys, "certs", str(tmp_path / "c"))
    _assert_one_line_error(again, "DIR: ")
    assert "never overwritten" in again.stderr
    for bad, option in ((["--host", "a b"], "--host"), (["--days", "0"], "--days"), (["--key-type", "dsa"],
                                                                                      "--key-type")):
        _assert_one_line_error(_main(capsys, "certs", str(tmp_path / "d"), *bad), option)
    assert not (tmp_path / "d").exists()


def _bad_out(tmp_path, kind):
    if kind == "empty":
        return ""
    if kind == "blank":
        return "   "
    f = tmp_path / "a_file"
    f.write_text("not a folder\n")
    if kind == "file":
        return str(f)
    if kind == "under-a-file":
        return str(f / "sub")
    if kind == "uncreatable":
        return "/proc/gspnav-no-such-folder/out"       # /proc refuses new folders (also to root)
    if kind == "read-only-fs":
        return "/sys/kernel"                            # exists, not writable (also for root)
    raise AssertionError(kind)


OUT_KINDS = ["empty", "blank", "file", "under-a-file", "uncreatable", "read-only-fs"]


@pytest.mark.parametrize("kind", OUT_KINDS)
@pytest.mark.parametrize("command", [MC + ["--runs", "2"], ["figures", "--only", "error_model.bias"], OWN],
                         ids=["montecarlo", "figures", "own-flight"])
def test_bad_out_is_one_line_exit_2(tmp_path, capsys, monkeypatch, command, kind):
    out = _bad_out(tmp_path, kind)
    monkeypatch.chdir(tmp_path)
    _assert_one_line_error(_main(capsys, *command, "--out", out), "--out")
    left = {p.name for p in tmp_path.iterdir()}
    assert left <= {"a_file"}, f"written into the current folder: {sorted(left)}"


def test_missing_out_is_one_line_exit_2():
    _assert_one_line_error(_cli(*MC), "--out")


def test_figures_without_out_is_one_line_exit_2(capsys):
    _assert_one_line_error(_main(capsys, "figures", "--only", "error_model.bias"), "--out")


# ----------------------------------------------------------------------------- help
def test_help(capsys):
    top = _main(capsys, "--help")
    assert top.returncode == 0 and "figures" in top.stdout and "montecarlo" in top.stdout
    sub = _main(capsys, "montecarlo", "--help")
    assert sub.returncode == 0 and "--runs" in sub.stdout and "normrnd" in sub.stdout
    for word in ("five_groups", "consistent", "manifest", "130"):          # choices and the contract
        assert word in sub.stdout, word
    fig = _main(capsys, "figures", "--help")
    assert fig.returncode == 0 and "manifest.json" in fig.stdout
    assert all(name in top.stdout for name in ("own-flight", "certs", "--version"))
    own = _main(capsys, "own-flight", "--help")
    for word in ("--t-correction", "--update-interval", "--site", "--out", "--dpi", "latitude_deg", "manifest.json"):
        assert word in own.stdout, word
    assert "--flight" in sub.stdout and "--update-interval" in sub.stdout


def test_version(capsys):
    import gspnav
    out = _main(capsys, "--version")
    want = rf"gspnav {re.escape(gspnav.__version__)}( \(commit [0-9a-f]{{40}}\))?\n"
    assert out.returncode == 0 and re.fullmatch(want, out.stdout), out.stdout
    commit = io.git_commit()
    assert (commit is None) == ("commit" not in out.stdout)


def test_the_command_line_defaults_are_the_package_s():
    """The defaults written in the parsers (no layer imported for them) are the listing's constants."""
    from gspnav.commands import own_flight
    from gspnav.estimation import correction, prepared
    args = own_flight.parser().parse_args(["x.csv"])
    assert (args.t_correction, args.update_interval) == (correction.T_CORRECTION_S, prepared.UPDATE_INTERVAL_S)


@pytest.mark.slow
def test_own_flight_out_writes_the_report_figures_curves_and_a_manifest(tmp_path, capsys):
    from gspnav.commands.own_flight import OUT_FILES
    out = tmp_path / "out"
    run = _main(capsys, *OWN, "--t-correction", "250", "--update-interval", "1.92", "--out", str(out))
    assert run.returncode == 0, run.stderr
    assert sorted(p.name for p in out.iterdir()) == sorted(OUT_FILES)
    report = (out / "report.md").read_text(encoding="utf-8")
    assert run.stdout.startswith(report) and "t_c = 250 s; filter updates every 1.92 s (32 samples)" in report
    data = _check_manifest(out / "manifest.json", {"t_correction_s": 250.0, "update_interval_s": 1.92})
    assert data["command"] == "own-flight" and data["settings"]["flight"].startswith("csv-")
    assert set(data["files"]) == set(OUT_FILES[:-1])
    for name in OUT_FILES:
        if name.endswith(".png"):
            assert _png_width(out / name) >= 800, name
    lines = (out / "curves.csv").read_text(encoding="utf-8").splitlines()
    header = lines[0].split(",")
    assert header[0] == "t_s" and "all_consistent_compensated_dr_m" in header and len(header) == 1 + 4 * 2 * 3
    t = [float(line.split(",", 1)[0]) for line in lines[1:]]
    assert t[0] == 0.0 and abs(t[1] - 0.06) < 1e-12


@pytest.mark.slow
def test_montecarlo_on_your_own_flight_records_it_and_never_shares_a_stem(tmp_path, capsys):
    from gspnav.model import telemetry
    from gspnav.model.identity import flight_id
    own = flight_id(telemetry.read_telemetry(EXAMPLE))
    stems = {}
    for label, extra in (("reference", []), ("own", ["--flight", EXAMPLE])):
        out = tmp_path / label
        run = _main(capsys, *MC, "--runs", "3", *extra, "--out", str(out))
        assert run.returncode == 0, run.stderr
        (js,) = [p for p in out.glob("*.json") if not p.name.endswith(".manifest.json")]
        stems[label] = js.stem
        settings = json.loads(js.read_text(encoding="utf-8"))["settings"]
        assert (settings["flight"] == own) == (label == "own") and settings["update_interval_s"] == 0.96
    assert stems["reference"] != stems["own"]


# ----------------------------------------------------------------------------- output sets
def _sha256(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _png_width(path):
    return int.from_bytes(path.read_bytes()[16:20], "big")


def _check_manifest(path, settings=None):
    data = json.loads(path.read_text(encoding="utf-8"))
    assert data["format"] == io.MANIFEST_FORMAT
    assert io.verify_manifest(path) == []
    for name, entry in data["files"].items():
        assert entry["sha256"] == _sha256(path.parent / name), name
    for k in ("python", "gspnav", "numpy", "scipy", "matplotlib"):
        assert data["versions"][k], k
    for k, v in (settings or {}).items():
        assert data["settings"][k] == v, k
    return data


@pytest.mark.slow
def test_two_settings_keep_separate_output_sets_with_manifests(tmp_path, capsys):
    common = ["montecarlo", "--runs", "3", "--seed", "5", "--scenario", "attitude", "--workers", "1", "--quiet",
              "--out", str(tmp_path)]
    a = _main(capsys, *common, "--no-figures")
    b = _main(capsys, *common, "--t-correction", "200")
    assert a.returncode == 0, a.stderr
    assert b.returncode == 0, b.stderr
    manifests = sorted(tmp_path.glob("*.manifest.json"))
    assert len(manifests) == 2, sorted(p.name for p in tmp_path.iterdir())
    sets = [_check_manifest(m) for m in manifests]
    by_tc = {s["settings"]["t_correction_s"]: (m, s) for m, s in zip(manifests, sets)}
    assert set(by_tc) == {295.5, 200.0}
    names = [set(s["files"]) for s in sets]
    assert not names[0] & names[1], "two settings never share a file name"
    assert len(by_tc[295.5][1]["files"]) == 2 and len(by_tc[200.0][1]["files"]) == 6   # csv, json (+ 4 png)
    every = {m.name for m in manifests} | names[0] | names[1]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(every), "no stray or temp files"
    for name in by_tc[200.0][1]["files"]:                               # figures of at least 800 px, --dpi 100
        if name.endswith(".png"):
            assert _png_width(tmp_path / name) >= 800, name
    for m, s in by_tc.values():
        assert s["settings"]["flight"].startswith("csv-") and "commit" in s
        stem = m.name[:-len(".manifest.json")]
        assert stem.startswith("montecarlo_attitude_consistent_nonlinear_n3_seed5_")
        summary = json.loads((tmp_path / f"{stem}.json").read_text())
        assert summary["settings"]["t_correction_s"] == s["settings"]["t_correction_s"]
        csv = (tmp_path / f"{stem}.csv").read_text().splitlines()
        assert len(csv) == 1 + 3
    # a changed file no longer matches its manifest
    m, s = by_tc[200.0]
    victim = tmp_path / sorted(s["files"])[0]
    victim.write_bytes(victim.read_bytes() + b" ")
    assert io.verify_manifest(m) == [victim.name]


@pytest.mark.slow
def test_figures_write_a_manifest_and_refuse_to_mix_dpi(tmp_path, capsys):
    ok = _main(capsys, "figures", "--only", "error_model.bias", "reference_flight.g_load", "--dpi", "40",
               "--quiet", "--out", str(tmp_path))
    assert ok.returncode == 0, ok.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["error_model.bias.md", "index.md", "manifest.json",
                                                           "reference_flight.g_load.png"]
    data = _check_manifest(tmp_path / "manifest.json", {"dpi": 40.0})
    assert sorted(data["files"]) == ["error_model.bias.md", "index.md", "reference_flight.g_load.png"]
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    mixed = _main(capsys, "figures", "--only", "reference_flight.g_load", "--dpi", "80", "--out", str(tmp_path))
    line = _assert_one_line_error(mixed, "--out")
    assert "dpi" in line
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before, "a refused run changes nothing"


@pytest.mark.slow
def test_campaign_streams_chunks_resumes_and_refuses_other_settings(tmp_path, capsys):
    """--campaign: Parquet chunk files, stop after --max-chunks, resume, summary; other settings: one line."""
    out = tmp_path / "camp"
    common = ["montecarlo", "--campaign", "--runs", "5", "--chunk", "2", "--seed", "3", "--scenario", "attitude",
              "--workers", "1", "--quiet", "--out", str(out)]
    first = _main(capsys, *common, "--max-chunks", "2")
    assert first.returncode == 0, first.stderr
    assert "2 of 3 stored" in first.stdout and "incomplete" in first.stdout
    stored = {p.name: p.read_bytes() for p in (out / "chunks").iterdir()}
    assert sorted(stored) == ["chunk-000000.parquet", "chunk-000001.parquet"]
    second = _main(capsys, *common)
    assert second.returncode == 0, second.stderr
    assert "1 chunks computed" in second.stdout and "3 of 3 stored" in second.stdout
    assert "Wilson" in second.stdout and "average NEES" in second.stdout and "on flight csv-" in second.stdout
    assert {p.name: p.read_bytes() for p in (out / "chunks").iterdir() if p.name in stored} == stored
    figures = ["end_dr.png", "nees.png", "nis.png", "reduction.png"]
    assert sorted(p.name for p in out.iterdir()) == sorted(["campaign.json", "chunks", *figures, "manifest.json",
                                                            "summary.json"])
    assert all(_png_width(out / f) >= 800 for f in figures)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["n_runs"] == 5 and summary["settings"]["seed"] == 3
    data = _check_manifest(out / "manifest.json")
    assert data["settings"]["settings"] == summary["settings"] and set(figures) < set(data["files"])
    other = _main(capsys, *[a if a != "3" else "4" for a in common])
    line = _assert_one_line_error(other, "--out")
    assert "other settings" in line and "seed 3 (asked 4)" in line


@pytest.mark.slow
def test_sweep_is_one_campaign_per_value_with_a_table(tmp_path, capsys):
    """--sweep t-correction=A,B: the campaigns of --t-correction A and B in sub-folders, sweep.csv from them."""
    common = ["montecarlo", "--runs", "4", "--chunk", "2", "--seed", "2", "--scenario", "attitude",
              "--workers", "1", "--quiet"]
    out = tmp_path / "sweep"
    first = _main(capsys, *common, "--sweep", "t-correction=250,320.5", "--max-chunks", "1", "--out", str(out))
    assert first.returncode == 0, first.stderr
    assert "incomplete" in first.stdout and not (out / "sweep.csv").exists()
    assert not list(out.rglob("manifest.json")), "an incomplete sweep has no manifest"
    done = _main(capsys, *common, "--sweep", "t-correction=250,320.5", "--no-figures", "--out", str(out))
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in out.iterdir()) == ["manifest.json", "sweep.csv", "t-correction-250",
                                                     "t-correction-320.5"]
    top = _check_manifest(out / "manifest.json")
    assert sorted(top["files"]) == ["sweep.csv", "t-correction-250/manifest.json", "t-correction-320.5/manifest.json"]
    assert top["settings"]["t-correction-250"]["t_correction_s"] == 250.0
    for point in ("t-correction-250", "t-correction-320.5"):
        _check_manifest(out / point / "manifest.json")
    rows = (out / "sweep.csv").read_text().splitlines()
    head = rows[0].split(",")
    assert head[:3] == ["point", "t-correction", "runs"] and len(rows) == 3
    from gspnav.experiments import campaign
    from gspnav.model.flight import load_reference
    flight = load_reference()
    for row, t in zip(rows[1:], ("250", "320.5")):
        single = tmp_path / f"single-{t}"                    # the campaign of --t-correction t, in Python
        campaign.run_campaign(flight, single, "attitude", "consistent", 4, 2, chunk=2, t_correction=float(t))
        want = json.loads((single / "summary.json").read_text())
        got = json.loads((out / f"t-correction-{t}" / "summary.json").read_text())
        assert got == want                                   # the point is that campaign, nothing else
        assert json.loads((single / "manifest.json").read_text())["settings"]["settings"] == \
            top["settings"][f"t-correction-{t}"]
        rec = dict(zip(head, row.split(",")))
        assert rec["point"] == f"t-correction-{t}" and rec["t-correction"] == t and rec["runs"] == "4"
        assert float(rec["compensated_end_dr_p50_m"]) == pytest.approx(want["end_dr_m"]["compensated"]["p50"],
                                                                       rel=1e-9)
        assert float(rec["anees_at_correction"]) == pytest.approx(want["consistency"]["anees_final"], rel=1e-9)
    assert rows[1] != rows[2]


# ----------------------------------------------------------------------------- signals
LONG_RUN = ["montecarlo", "--runs", "5000", "--seed", "1", "--workers", "1", "--quiet", "--no-figures"]


def _default_sigint():
    """In the child: Ctrl-C as in an interactive shell (a test runner's worker may ignore SIGINT, and
    a process started with SIGINT ignored keeps ignoring it, as a background job of a shell does)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(args):
    return subprocess.Popen([sys.executable, "-m", "gspnav", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=_env(), preexec_fn=_default_sigint)


def _no_temp_files(folder):
    left = [p.name for p in folder.rglob("*") if p.name.endswith(".tmp")]
    assert left == [], f"temp files left behind: {left}"


@pytest.mark.slow
@pytest.mark.parametrize("sig, code, word", [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated")],
                         ids=["SIGINT", "SIGTERM"])
def test_signal_while_computing_exits_with_one_line(tmp_path, sig, code, word):
    proc = _start([*LONG_RUN, "--out", str(tmp_path)])
    try:
        first = proc.stdout.readline()                # printed once the options are checked, before the runs
        assert first.startswith("montecarlo: 5000 runs"), first + proc.stderr.read()
        time.sleep(1.0)                               # inside the simulation (5000 runs take much longer)
        proc.send_signal(sig)
        stdout, stderr = proc.communicate(timeout=TIMEOUT_S)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == code, (proc.returncode, stderr)
    assert stderr.splitlines() == [f"python -m gspnav montecarlo: {word}"], stderr
    _no_temp_files(tmp_path)
    assert list(tmp_path.iterdir()) == [], "nothing is written before the simulation ends"


#: Runs the command line in a child that signals itself during the ``n``-th fsync of an atomic
#: write, i.e. while that write's temp file exists (a deterministic "signal while writing").
_SIGNAL_WHILE_WRITING = """
import os, runpy, sys
sig, n = int(sys.argv[1]), int(sys.argv[2])
calls = [0]
real_fsync = os.fsync
def fsync(fd):
    calls[0] += 1
    if calls[0] == n:
        os.kill(os.getpid(), sig)
    return real_fsync(fd)
os.fsync = fsync
sys.argv = ["gspnav", *sys.argv[3:]]
runpy.run_module("gspnav", run_name="__main__", alter_sys=True)
"""


@pytest.mark.slow
@pytest.mark.parametrize("sig, code, word", [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated")],
                         ids=["SIGINT", "SIGTERM"])
def test_signal_while_writing_leaves_no_temp_file_and_no_manifest(tmp_path, sig, code, word):
    args = ["montecarlo", "--runs", "2", "--seed", "3", "--scenario", "attitude", "--workers", "1", "--quiet",
            "--no-figures", "--out", str(tmp_path)]
    out = subprocess.run([sys.executable, "-c", _SIGNAL_WHILE_WRITING, str(int(sig)), "2", *args],
                         capture_output=True, text=True, timeout=TIMEOUT_S, env=_env(), preexec_fn=_default_sigint)
    assert out.returncode == code, (out.returncode, out.stderr)
    assert out.stderr.splitlines() == [f"python -m gspnav montecarlo: {word}"], out.stderr
    _no_temp_files(tmp_path)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert len(names) == 1 and names[0].endswith(".csv"), names   # the first file; the second was cut short
    assert not list(tmp_path.glob("*.manifest.json")), "an incomplete set has no manifest"


# ----------------------------------------------------------------------------- gspnav.base.io in process
@pytest.mark.parametrize("exc", [KeyboardInterrupt, OSError, RuntimeError])
def test_atomic_write_removes_its_temp_file_on_any_exception(tmp_path, monkeypatch, exc):
    target = tmp_path / "f.bin"
    target.write_bytes(b"old")

    def boom(fd):
        assert len(list(tmp_path.glob(".f.bin.*.tmp"))) == 1     # the temp file exists at this point
        raise exc("cut")

    monkeypatch.setattr(os, "fsync", boom)
    with pytest.raises(exc):
        io.atomic_write_bytes(target, b"new")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.bin"]
    assert target.read_bytes() == b"old"


def test_manifest_names_files_relative_and_refuses_outsiders(tmp_path):
    (tmp_path / "sub").mkdir()
    f = tmp_path / "sub" / "x.txt"
    f.write_text("x\n")
    m = io.write_manifest(tmp_path / "manifest.json", "test", {"a": 1}, [f])
    data = json.loads(m.read_text())
    assert list(data["files"]) == ["sub/x.txt"] and data["files"]["sub/x.txt"]["sha256"] == _sha256(f)
    assert data["settings_sha256"] == hashlib.sha256(b'{"a":1}').hexdigest()
    f.unlink()
    assert io.verify_manifest(m) == ["sub/x.txt"]
    other = tmp_path.parent / f"{tmp_path.name}-outside.txt"
    other.write_text("y\n")
    try:
        with pytest.raises(ValueError, match="files"):
            io.write_manifest(tmp_path / "manifest.json", "test", {}, [other])
    finally:
        other.unlink()


def test_manifest_records_the_version_and_the_commit_and_never_fails_without_git(tmp_path, monkeypatch):
    """gspnav.__version__ always; the checkout's HEAD when run from one, no commit otherwise (no git, a slow git,
    an installed package outside a checkout)."""
    import gspnav
    (tmp_path / "x.txt").write_text("x\n")

    def written():
        return json.loads(io.write_manifest(tmp_path / "manifest.json", "test", {}, [tmp_path / "x.txt"]).read_text())

    data = written()
    assert data["versions"]["gspnav"] == gspnav.__version__
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(gspnav.__file__))))
    head = subprocess.run(["git", "-C", root, "rev-parse", "HEAD"], capture_output=True, text=True)
    if head.returncode == 0:
        assert data["commit"] == head.stdout.strip()
    monkeypatch.setenv("PATH", str(tmp_path))                      # no git on the PATH
    assert "commit" not in written()
    monkeypatch.undo()

    def slow(*args, **kwargs):
        raise subprocess.TimeoutExpired(args[0], kwargs["timeout"])
    monkeypatch.setattr(io.subprocess, "run", slow)
    assert "commit" not in written()
    monkeypatch.undo()
    (tmp_path / "site" / "gspnav").mkdir(parents=True)             # an installed copy, not a checkout
    monkeypatch.setattr(gspnav, "__file__", str(tmp_path / "site" / "gspnav" / "__init__.py"))
    assert "commit" not in written() and io.git_commit() is None


DAMAGED_MANIFESTS = {
    "not JSON": ('{"format": "gspnav-output-manifest/1", "files": {', r"not valid JSON .* write it again"),
    "a list": ("[]", r"not a manifest of format 'gspnav-output-manifest/1' \(got 'list'\)"),
    "another format": ('{"format": "other/2", "files": {}}', r"not a manifest of format .* \(got 'other/2'\)"),
    "files not an object": ('{"format": "gspnav-output-manifest/1", "files": ["x.txt"]}',
                            r"'files' must be an object of file name -> sha256"),
    "a file outside": ('{"format": "gspnav-output-manifest/1", "files": {"../x.txt": {"sha256": "0"}}}',
                       r"file '\.\./x\.txt' is not a name inside the manifest's folder"),
    "no sha256": ('{"format": "gspnav-output-manifest/1", "files": {"x.txt": {"bytes": 2}}}',
                  r"file 'x\.txt' has no sha256"),
}


@pytest.mark.parametrize("case", list(DAMAGED_MANIFESTS))
def test_damaged_manifest_is_one_error_naming_it(tmp_path, case):
    text, message = DAMAGED_MANIFESTS[case]
    path = tmp_path / "m.manifest.json"
    path.write_text(text)
    with pytest.raises(ValueError, match="^" + re.escape(f"manifest {str(path)!r}: ") + message):
        io.verify_manifest(path)


@pytest.mark.slow
def test_own_flight_site_option_for_a_csv_without_a_sidecar(tmp_path, capsys):
    """A CSV alone fails naming --site (one line); with --site the chain runs on that site."""
    import shutil
    bare = tmp_path / "bare.csv"
    shutil.copy(EXAMPLE, bare)
    _assert_one_line_error(_main(capsys, "own-flight", str(bare)), "--site: no sidecar JSON and no --site")
    run = _main(capsys, "own-flight", str(bare), "--site", SITE)
    assert run.returncode == 0, run.stderr
    assert "| launch site | V |" in run.stdout


@pytest.mark.slow
def test_a_campaign_on_your_own_flight_is_not_resumed_with_another(tmp_path, capsys):
    """montecarlo --campaign --flight: the campaign records the file's flight; the same folder resumed on the
    reference flight is refused in one line naming both flights, and a sweep runs on the file's flight too."""
    from gspnav.experiments import campaign
    from gspnav.model import telemetry
    from gspnav.model.flight import load_reference
    from gspnav.model.identity import flight_id
    own, ref = flight_id(telemetry.read_telemetry(EXAMPLE)), flight_id(load_reference())
    out = tmp_path / "c"
    run = _main(capsys, *MC, "--campaign", "--runs", "4", "--chunk", "2", "--flight", EXAMPLE, "--out", str(out))
    assert run.returncode == 0, run.stderr
    assert campaign.read_record(out)["settings"]["flight"] == own
    line = _assert_one_line_error(_main(capsys, *MC, "--campaign", "--runs", "4", "--chunk", "2", "--out", str(out)),
                                  own)
    assert ref in line
    sweep = tmp_path / "s"
    run = _main(capsys, *MC, "--sweep", "t-correction=250,300", "--runs", "2", "--chunk", "2", "--flight", EXAMPLE,
                "--out", str(sweep))
    assert run.returncode == 0, run.stderr
    assert {campaign.read_record(p)["settings"]["flight"] for p in sweep.iterdir() if p.is_dir()} == {own}
