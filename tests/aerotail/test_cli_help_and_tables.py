"""Every command's --help is true, and its human output is worded.

The help text of each command (root, groups and leaves) is read whole, at a
width that wraps nothing: each ``aerotail A B`` it names (quoted, or
starting with a command: "no aerotail command" is prose) is a command, each
option after such a name is that command's, and every other ``--option`` is
the command's own (a group's: one of its commands').  The plain outputs of
quick invocations hold no ``None`` and no key of a record
(``speed_m_per_s``), only words.
"""

import contextlib
import io
import re
import shlex
from pathlib import Path

import click
import pytest

from aerotail.cli import cli, main

#: The data the examples ship (a small study file among them).
EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "data"


def _commands():
    found = {}

    def walk(command, path):
        found[path] = command
        if isinstance(command, click.Group):
            ctx = click.Context(command, info_name=path[-1] if path else "aerotail")
            for name in command.list_commands(ctx):
                walk(command.get_command(ctx, name), path + (name,))

    walk(cli, ())
    return found


COMMANDS = _commands()
#: ``aerotail`` and the words after it, and the options given after them.
MENTION = re.compile(r"aerotail((?: [a-z][a-z0-9-]*)+)((?: --[a-z][a-z0-9-]*(?: [^ '\"`,;)]+)?)*)")
OPTION = re.compile(r"(?<![\w-])--[a-z][a-z0-9-]*[a-z0-9]")


def _options(command) -> set[str]:
    own = {"--help"}.union(*(set(p.opts) | set(p.secondary_opts) for p in command.params
                             if isinstance(p, click.Option)))
    if isinstance(command, click.Group):
        ctx = click.Context(command)
        return own.union(*(_options(command.get_command(ctx, name)) for name in command.list_commands(ctx)))
    return own


def _resolve(words: list[str]) -> tuple[tuple[str, ...], list[str]]:
    """The longest command path at the start of ``words``, and the words left."""
    path = ()
    for word in words:
        if path + (word,) in COMMANDS:
            path += (word,)
        else:
            break
    return path, words[len(path):]


def help_faults(path: tuple[str, ...]) -> list[str]:
    command = COMMANDS[path]
    ctx = click.Context(command, info_name=" ".join(("aerotail",) + path), terminal_width=10_000,
                        max_content_width=10_000)
    text = command.get_help(ctx)
    faults = []
    rest = text
    for match in MENTION.finditer(text):
        named, left = _resolve(match.group(1).split())
        quoted = match.start() > 0 and text[match.start() - 1] in "'`\""
        if not named and not quoted:
            continue  # prose ("files of no aerotail command"), not a command line
        if not named or (isinstance(COMMANDS[named], click.Group) and left):
            faults.append(f"names 'aerotail{match.group(1)}', no command")
            continue
        for option in OPTION.findall(match.group(2)):
            if option not in _options(COMMANDS[named]):
                faults.append(f"names 'aerotail {' '.join(named)} {option}', no option of it")
        rest = rest.replace(match.group(0), " ", 1)
    own = _options(command)
    faults += [f"names {option}, no option of it" for option in OPTION.findall(rest) if option not in own]
    return faults


@pytest.mark.parametrize("path", sorted(COMMANDS), ids=lambda p: " ".join(("aerotail",) + p))
def test_every_help_names_only_commands_and_options_that_exist(path):
    assert help_faults(path) == []


def test_the_help_check_finds_a_false_command(monkeypatch):
    command = COMMANDS[("di", "shape")]
    monkeypatch.setattr(command, "help", command.help + " See 'aerotail di shapes' and 'aerotail di shape --lst'.")
    assert help_faults(("di", "shape")) == ["names 'aerotail di shapes', no command",
                                            "names 'aerotail di shape --lst', no option of it"]


def test_the_help_check_finds_a_false_option():
    # di shape's help once sent its reader to a --list it did not have.
    command = COMMANDS[("di", "shape")]
    settings = next(p for p in command.params if p.name == "settings")
    kept = settings.help
    settings.help = "Shape parameter (see --list); repeatable."
    try:
        assert help_faults(("di", "shape")) == ["names --list, no option of it"]
    finally:
        settings.help = kept


# --------------------------------------------------------------------------- worded tables

#: Quick invocations, their plain output read; ``{tmp}`` is a fresh folder.
PLAIN = [
    "di speed --torque 5mNm --cd 1.4 --area 9cm2 --lever-arm 5cm",
    "di torque --ribs 2 --rim 3cm --cd 1.4 --omega 150rad/s",
    "frame budget --balancer-mass 5g --fraction 0.1 --section-diameter 2mm --density 1.11g/cm3",
    "frame optimise --frame-length 12cm",
    "gears design --body-mass 100g --jump-height 1m --stroke 0.2m",
    "di shape list",
    "di shape plate --perimeter 8cm --no-preview --out {tmp}/plate",
    "cfd case --design {tmp}/plate/design.json --out {tmp}/case",
    "cfd rotor-case --stl {tmp}/plate/di.stl --omega 100rad/s --out {tmp}/rotor",
    "cfd submit --slurm --dry-run {tmp}/case",
    "gears spur --teeth 20 --module 1mm --out {tmp}/spur",
    "di build --ribs 2 --rim 3cm --no-preview --balancer-mass 5g --fraction 0.1 --out {tmp}/di",
    "rank {tmp}/cds.csv --omega 150rad/s --out {tmp}/ranked --no-plot",
    "gears simulate --body-mass 100g --jump-height 1m --stroke 0.2m --actuator-mass 10g --slope 1.5/m --g0 1.96",
    "study run {examples}/small-study.toml --no-preview --out {tmp}/study",
]
#: A record key: lower-case words joined by ``_`` (file names, paths,
#: ``C_d`` and a ``--set NAME=VALUE`` setting's name are not).
KEY = re.compile(r"(?<![\w./-])[a-z][a-z0-9]*(?:_[a-z0-9]+)+(?![\w./=-])")


def plain_output(args: list[str]) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(args)
    return status, out.getvalue() + err.getvalue()


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("plain")
    # Two rig designs and one with no C_d, which is listed unranked.
    (tmp / "cds.csv").write_text("design,cd\na.1,1.4\na.2,1.2\ne.1,\n")
    shown = {}
    for line in PLAIN:
        status, text = plain_output(shlex.split(line.format(tmp=tmp, examples=EXAMPLES)))
        assert status == 0, (line, text)
        shown[line] = text
    return shown


@pytest.mark.parametrize("line", PLAIN)
def test_plain_output_is_worded(outputs, line):
    text = outputs[line]
    assert not re.search(r"\bNone\b", text), text
    assert KEY.findall(text) == [], text


def test_the_key_pattern_finds_a_raw_key():
    assert KEY.findall("│ speed_m_per_s │ 11.38 │") == ["speed_m_per_s"]
    assert KEY.findall("wrote mesh_check.json in out/best_pair, C_d 1.4") == []


def test_keys_in_words_with_their_unit_once():
    from aerotail.cli.tables import worded_rows

    rows = worded_rows({"speed_m_per_s": 16.0, "frontal_area_m2": 0.00175, "cd_window_std": 7e-5,
                        "residuals": {"Ux": 3.1e-5, "omega": 2.9e-6}, "time_step_s": None,
                        "omega_rad_per_s": 150.0, "cells": 26734, "status": "not_converged"})
    assert rows == [("speed", "16", "m/s"), ("frontal area", "17.5", "cm^2"),
                    ("C_d window spread (std)", "7e-05", ""), ("residuals: Ux", "3.1e-05", ""),
                    ("residuals: omega", "2.9e-06", ""), ("time step", "-", ""), ("omega", "150", "rad/s"),
                    ("cells", "26,734", ""), ("status", "not converged", "")]
