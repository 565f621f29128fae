"""`bnc import`: small PDDL domains written here, grounded, written, checked and run."""

from __future__ import annotations

import json

import pytest

from bndsl import check_source
from bndsl.cli.main import main
from bndsl.pddl_import import PddlError, import_pddl

LOGISTICS = """
(define (domain haul)
  (:requirements :strips :typing)
  (:types vehicle place - object truck - vehicle crate)
  (:predicates (at ?v - vehicle ?p - place) (road ?from - place ?to - place)
               (on ?c - crate ?p - place) (loaded ?c - crate ?v - vehicle))
  (:action drive
    :parameters (?v - vehicle ?from - place ?to - place)
    :precondition (and (at ?v ?from) (road ?from ?to))
    :effect (and (not (at ?v ?from)) (at ?v ?to)))
  (:action load
    :parameters (?c - crate ?v - truck ?p - place)
    :precondition (and (on ?c ?p) (at ?v ?p))
    :effect (and (not (on ?c ?p)) (loaded ?c ?v)))
  (:action unload
    :parameters (?c - crate ?v - truck ?p - place)
    :precondition (and (loaded ?c ?v) (at ?v ?p))
    :effect (and (not (loaded ?c ?v)) (on ?c ?p))))
"""

LOGISTICS_PROBLEM = """
(define (problem move-one) (:domain haul)
  (:objects t1 - truck depot shop island - place box - crate)
  (:init (at t1 depot) (on box depot) (road depot shop) (road shop depot))
  (:goal (on box shop)))
"""

BLOCKS = """
(define (domain blocks)
  (:requirements :strips :negative-preconditions :equality)
  (:predicates (on ?x ?y) (ontable ?x) (clear ?x) (holding ?x))
  (:action pick-up :parameters (?x)
    :precondition (and (clear ?x) (ontable ?x) (not (holding ?x)))
    :effect (and (not (ontable ?x)) (not (clear ?x)) (holding ?x)))
  (:action put-down :parameters (?x)
    :precondition (holding ?x)
    :effect (and (not (holding ?x)) (clear ?x) (ontable ?x)))
  (:action stack :parameters (?x ?y)
    :precondition (and (holding ?x) (clear ?y) (not (= ?x ?y)))
    :effect (and (not (holding ?x)) (not (clear ?y)) (clear ?x) (on ?x ?y)))
  (:action unstack :parameters (?x ?y)
    :precondition (and (on ?x ?y) (clear ?x) (not (= ?x ?y)))
    :effect (and (holding ?x) (clear ?y) (not (clear ?x)) (not (on ?x ?y)))))
"""

BLOCKS_PROBLEM = """
(define (problem two) (:domain blocks)
  (:objects a b)
  (:init (ontable a) (ontable b) (clear a) (clear b))
  (:goal (and (on a b) (not (holding b)))))
"""


def write(tmp_path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def imported(tmp_path, domain: str, problem: str) -> str:
    return import_pddl(write(tmp_path, "domain.pddl", domain), write(tmp_path, "problem.pddl", problem))


def behaviors(text: str) -> list[str]:
    return [line.split()[1] for line in text.splitlines() if line.startswith("behavior ")]


def test_typing_static_facts_and_reachability(tmp_path):
    text = imported(tmp_path, LOGISTICS, LOGISTICS_PROBLEM)
    # Only trucks load; `road` is static, so there is no drive to or from the island
    # and no `road_…` proposition; nothing ever reaches the island, so no load there.
    assert behaviors(text) == ["drive_t1_depot_shop", "drive_t1_shop_depot", "load_box_t1_depot",
                               "load_box_t1_shop", "unload_box_t1_depot", "unload_box_t1_shop"]
    assert "road" not in text and "island" not in text
    assert "params {\n    state = strips\n}" in text
    network, diagnostics = check_source(text, "out.bn")
    assert network is not None and diagnostics == []


def test_negative_preconditions_become_complements_and_equality_is_decided(tmp_path):
    text = imported(tmp_path, BLOCKS, BLOCKS_PROBLEM)
    assert "stack_a_a" not in text and "unstack_b_b" not in text
    assert "sensor not_holding_a" in text and "goal not_holding_b" in text
    network, diagnostics = check_source(text, "out.bn")
    assert diagnostics == []
    pick = network.behaviors[network.behavior_index("pick_up_a")]
    assert "not_holding_a" in [network.sensors[s].name for s in pick.pre]
    assert "not_holding_a" in [network.sensors[s].name for s in pick.del_sensors]
    put = network.behaviors[network.behavior_index("put_down_a")]
    assert "not_holding_a" in [network.sensors[s].name for s in put.add_sensors]


def test_imported_network_is_fmt_clean_and_reaches_its_goals(tmp_path, capsys):
    domain, problem = write(tmp_path, "d.pddl", BLOCKS), write(tmp_path, "p.pddl", BLOCKS_PROBLEM)
    out = str(tmp_path / "two.bn")
    assert main(["import", domain, problem, "-o", out]) == 0
    assert main(["fmt", "--check", out]) == 0
    assert main(["check", out]) == 0
    capsys.readouterr()
    assert main(["run", out, "--world", "symbolic", "--plan", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["achieved"] and summary["selections"] == summary["optimum"] == 2


@pytest.mark.parametrize("domain, line, col, requirement", [
    (BLOCKS.replace(":equality)", ":equality :conditional-effects)"), 3, 60, ":conditional-effects"),
    (BLOCKS.replace("(:requirements :strips", "(:requirements :durative-actions :strips"), 3, 18,
     ":durative-actions"),
])
def test_an_unsupported_requirement_is_one_located_line_exit_2(tmp_path, capsys, domain, line, col, requirement):
    path = write(tmp_path, "d.pddl", domain)
    status = main(["import", path, write(tmp_path, "p.pddl", BLOCKS_PROBLEM)])
    err = capsys.readouterr().err
    assert status == 2 and len(err.strip().splitlines()) == 1
    assert err.startswith(f"{path}:{line}:{col}: error: unsupported PDDL requirement `{requirement}`")


def test_an_undeclared_construct_names_the_requirement_it_needs(tmp_path):
    domain = BLOCKS.replace("(holding ?x)))\n  (:action put-down",
                            "(holding ?x) (when (clear ?x) (ontable ?x))))\n  (:action put-down")
    with pytest.raises(PddlError) as caught:
        imported(tmp_path, domain, BLOCKS_PROBLEM)
    assert caught.value.status == 2 and "`:conditional-effects`" in caught.value.message
    assert (caught.value.line, caught.value.column) == (7, 67)


def test_syntax_errors_and_missing_files_are_one_line_exit_1(tmp_path, capsys):
    broken = write(tmp_path, "d.pddl", BLOCKS.replace("(:action put-down", "(:action put-down ))"))
    assert main(["import", broken, write(tmp_path, "p.pddl", BLOCKS_PROBLEM)]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"{broken}:") and "PDDL syntax error" in err and len(err.strip().splitlines()) == 1
    assert main(["import", str(tmp_path / "none.pddl"), broken]) == 1
    assert "no such file" in capsys.readouterr().err


def test_a_grounding_beyond_the_limit_stops_with_a_message(tmp_path):
    with pytest.raises(PddlError, match="grounding exceeds 3 operators"):
        import_pddl(write(tmp_path, "d.pddl", BLOCKS), write(tmp_path, "p.pddl", BLOCKS_PROBLEM), max_operators=3)


def test_an_unreachable_goal_is_an_error(tmp_path):
    problem = LOGISTICS_PROBLEM.replace("(:goal (on box shop))", "(:goal (on box island))")
    with pytest.raises(PddlError, match="goal `\\(on box island\\)` can never hold"):
        imported(tmp_path, LOGISTICS, problem)


def test_a_construct_without_its_requirement_is_located(tmp_path):
    forall = ("(define (domain d)\n  (:requirements :strips)\n  (:predicates (p ?x) (q))\n"
              "  (:action a :parameters () :precondition (forall (?x) (p ?x)) :effect (q)))\n")
    with pytest.raises(PddlError) as caught:
        imported(tmp_path, forall, "(define (problem p) (:domain d) (:objects o) (:init) (:goal (q)))")
    assert caught.value.status == 2 and (caught.value.line, caught.value.column) == (4, 43)
    assert caught.value.message.startswith("`forall` needs the PDDL requirement `:universal-preconditions`")
    undeclared = BLOCKS.replace(" :equality", "")
    with pytest.raises(PddlError) as caught:
        imported(tmp_path, undeclared, BLOCKS_PROBLEM)
    assert caught.value.status == 1 and "`=` needs the PDDL requirement `:equality`" in caught.value.message
