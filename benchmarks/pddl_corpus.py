"""The STRIPS benchmark corpus: well-known planning domains, instances generated here.

Blocks world (3–8 blocks, two random instances per size), gripper (1–8 balls), towers
of Hanoi (3–5 discs), a small logistics and miconic (elevator) instances.  The domains
are written from their textbook definitions; every instance comes from a seeded
generator, so the corpus is the same on every machine.

    python benchmarks/pddl_corpus.py DIR     # writes DIR/<name>-domain.pddl, DIR/<name>.pddl
"""

from __future__ import annotations

import random
import sys
from dataclasses import dataclass
from pathlib import Path

BLOCKS = """(define (domain blocks)
  (:requirements :strips :equality)
  (:predicates (on ?x ?y) (ontable ?x) (clear ?x) (handempty) (holding ?x))
  (:action pick-up
    :parameters (?x)
    :precondition (and (clear ?x) (ontable ?x) (handempty))
    :effect (and (not (ontable ?x)) (not (clear ?x)) (not (handempty)) (holding ?x)))
  (:action put-down
    :parameters (?x)
    :precondition (holding ?x)
    :effect (and (not (holding ?x)) (clear ?x) (handempty) (ontable ?x)))
  (:action stack
    :parameters (?x ?y)
    :precondition (and (holding ?x) (clear ?y) (not (= ?x ?y)))
    :effect (and (not (holding ?x)) (not (clear ?y)) (clear ?x) (handempty) (on ?x ?y)))
  (:action unstack
    :parameters (?x ?y)
    :precondition (and (on ?x ?y) (clear ?x) (handempty) (not (= ?x ?y)))
    :effect (and (holding ?x) (clear ?y) (not (clear ?x)) (not (handempty)) (not (on ?x ?y)))))
"""

GRIPPER = """(define (domain gripper)
  (:requirements :strips :typing :equality)
  (:types room ball gripper)
  (:predicates (at-robby ?r - room) (at ?b - ball ?r - room) (free ?g - gripper)
               (carry ?b - ball ?g - gripper))
  (:action move
    :parameters (?from - room ?to - room)
    :precondition (and (at-robby ?from) (not (= ?from ?to)))
    :effect (and (at-robby ?to) (not (at-robby ?from))))
  (:action pick
    :parameters (?b - ball ?r - room ?g - gripper)
    :precondition (and (at ?b ?r) (at-robby ?r) (free ?g))
    :effect (and (carry ?b ?g) (not (at ?b ?r)) (not (free ?g))))
  (:action drop
    :parameters (?b - ball ?r - room ?g - gripper)
    :precondition (and (carry ?b ?g) (at-robby ?r))
    :effect (and (at ?b ?r) (free ?g) (not (carry ?b ?g)))))
"""

HANOI = """(define (domain hanoi)
  (:requirements :strips)
  (:predicates (clear ?x) (on ?x ?y) (smaller ?x ?y))
  (:action move
    :parameters (?disc ?from ?to)
    :precondition (and (smaller ?to ?disc) (on ?disc ?from) (clear ?disc) (clear ?to))
    :effect (and (clear ?from) (on ?disc ?to) (not (on ?disc ?from)) (not (clear ?to)))))
"""

LOGISTICS = """(define (domain logistics)
  (:requirements :strips :typing :equality)
  (:types truck airplane - vehicle package vehicle - physobj airport location - place
          city place physobj - object)
  (:predicates (in-city ?loc - place ?city - city) (at ?obj - physobj ?loc - place)
               (in ?pkg - package ?veh - vehicle))
  (:action load-truck
    :parameters (?pkg - package ?truck - truck ?loc - place)
    :precondition (and (at ?truck ?loc) (at ?pkg ?loc))
    :effect (and (not (at ?pkg ?loc)) (in ?pkg ?truck)))
  (:action load-airplane
    :parameters (?pkg - package ?airplane - airplane ?loc - place)
    :precondition (and (at ?pkg ?loc) (at ?airplane ?loc))
    :effect (and (not (at ?pkg ?loc)) (in ?pkg ?airplane)))
  (:action unload-truck
    :parameters (?pkg - package ?truck - truck ?loc - place)
    :precondition (and (at ?truck ?loc) (in ?pkg ?truck))
    :effect (and (not (in ?pkg ?truck)) (at ?pkg ?loc)))
  (:action unload-airplane
    :parameters (?pkg - package ?airplane - airplane ?loc - place)
    :precondition (and (in ?pkg ?airplane) (at ?airplane ?loc))
    :effect (and (not (in ?pkg ?airplane)) (at ?pkg ?loc)))
  (:action drive-truck
    :parameters (?truck - truck ?loc-from - place ?loc-to - place ?city - city)
    :precondition (and (at ?truck ?loc-from) (in-city ?loc-from ?city) (in-city ?loc-to ?city)
                       (not (= ?loc-from ?loc-to)))
    :effect (and (not (at ?truck ?loc-from)) (at ?truck ?loc-to)))
  (:action fly-airplane
    :parameters (?airplane - airplane ?loc-from - airport ?loc-to - airport)
    :precondition (and (at ?airplane ?loc-from) (not (= ?loc-from ?loc-to)))
    :effect (and (not (at ?airplane ?loc-from)) (at ?airplane ?loc-to))))
"""

MICONIC = """(define (domain miconic)
  (:requirements :strips :typing :negative-preconditions)
  (:types passenger floor)
  (:predicates (origin ?p - passenger ?f - floor) (destin ?p - passenger ?f - floor)
               (above ?f1 - floor ?f2 - floor) (boarded ?p - passenger) (served ?p - passenger)
               (lift-at ?f - floor))
  (:action board
    :parameters (?f - floor ?p - passenger)
    :precondition (and (lift-at ?f) (origin ?p ?f) (not (boarded ?p)) (not (served ?p)))
    :effect (boarded ?p))
  (:action depart
    :parameters (?f - floor ?p - passenger)
    :precondition (and (lift-at ?f) (destin ?p ?f) (boarded ?p))
    :effect (and (not (boarded ?p)) (served ?p)))
  (:action up
    :parameters (?f1 - floor ?f2 - floor)
    :precondition (and (lift-at ?f1) (above ?f1 ?f2))
    :effect (and (lift-at ?f2) (not (lift-at ?f1))))
  (:action down
    :parameters (?f1 - floor ?f2 - floor)
    :precondition (and (lift-at ?f1) (above ?f2 ?f1))
    :effect (and (lift-at ?f2) (not (lift-at ?f1)))))
"""


@dataclass(frozen=True)
class Instance:
    name: str
    family: str
    domain: str
    problem: str


def _problem(name: str, domain: str, objects: str, init: list[str], goal: list[str]) -> str:
    return (f"(define (problem {name}) (:domain {domain})\n  (:objects {objects})\n"
            f"  (:init {' '.join(init)})\n  (:goal (and {' '.join(goal)})))\n")


def _towers(blocks: list[str], rng: random.Random) -> list[list[str]]:
    """A random arrangement of ``blocks`` into towers (bottom first)."""
    order = blocks[:]
    rng.shuffle(order)
    towers: list[list[str]] = []
    for block in order:
        if towers and rng.random() < 0.6:
            rng.choice(towers).append(block)
        else:
            towers.append([block])
    return towers


def _tower_facts(towers: list[list[str]]) -> list[str]:
    facts = []
    for tower in towers:
        facts.append(f"(ontable {tower[0]})")
        facts += [f"(on {upper} {lower})" for lower, upper in zip(tower, tower[1:])]
        facts.append(f"(clear {tower[-1]})")
    return facts


def blocks(n: int, seed: int) -> Instance:
    rng = random.Random(1000 * n + seed)
    names = [chr(ord("a") + i) for i in range(n)]
    while True:                  # a goal that already holds is no instance
        start = _tower_facts(_towers(names, rng))
        goal_facts = [f for f in _tower_facts(_towers(names, rng)) if f.startswith("(on ")]
        if goal_facts and not set(goal_facts) <= set(start):
            break
    name = f"blocks-{n}-{seed}"
    return Instance(name, "blocks", BLOCKS,
                    _problem(name, "blocks", " ".join(names), start + ["(handempty)"], goal_facts))


def gripper(n: int) -> Instance:
    balls = [f"ball{i}" for i in range(1, n + 1)]
    name = f"gripper-{n}"
    init = ["(at-robby rooma)", "(free left)", "(free right)"] + [f"(at {b} rooma)" for b in balls]
    return Instance(name, "gripper", GRIPPER, _problem(
        name, "gripper", f"rooma roomb - room left right - gripper {' '.join(balls)} - ball",
        init, [f"(at {b} roomb)" for b in balls]))


def hanoi(n: int) -> Instance:
    discs = [f"d{i}" for i in range(1, n + 1)]              # d1 is the smallest
    pegs = ["peg1", "peg2", "peg3"]
    init = [f"(smaller {p} {d})" for p in pegs for d in discs]
    init += [f"(smaller {discs[j]} {discs[i]})" for i in range(n) for j in range(i + 1, n)]
    init += ["(clear peg2)", "(clear peg3)", "(clear d1)", f"(on {discs[-1]} peg1)"]
    init += [f"(on {discs[i]} {discs[i + 1]})" for i in range(n - 1)]
    goal = [f"(on {discs[-1]} peg3)"] + [f"(on {discs[i]} {discs[i + 1]})" for i in range(n - 1)]
    name = f"hanoi-{n}"
    return Instance(name, "hanoi", HANOI, _problem(name, "hanoi", " ".join(pegs + discs), init, goal))


def logistics(packages: int, seed: int) -> Instance:
    rng = random.Random(seed)
    places = {"city1": ["c1-airport", "c1-post"], "city2": ["c2-airport", "c2-post"]}
    every = [p for ps in places.values() for p in ps]
    pkgs = [f"pkg{i}" for i in range(1, packages + 1)]
    init = [f"(in-city {p} {c})" for c, ps in places.items() for p in ps]
    init += ["(at truck1 c1-post)", "(at truck2 c2-airport)", "(at plane1 c1-airport)"]
    start = {p: rng.choice(every) for p in pkgs}
    goal = {p: rng.choice([q for q in every if q != start[p]]) for p in pkgs}
    init += [f"(at {p} {start[p]})" for p in pkgs]
    name = f"logistics-{packages}-{seed}"
    objects = ("city1 city2 - city c1-airport c2-airport - airport c1-post c2-post - location "
               f"truck1 truck2 - truck plane1 - airplane {' '.join(pkgs)} - package")
    return Instance(name, "logistics", LOGISTICS,
                    _problem(name, "logistics", objects, init, [f"(at {p} {goal[p]})" for p in pkgs]))


def miconic(floors: int, passengers: int, seed: int) -> Instance:
    rng = random.Random(seed)
    fs = [f"f{i}" for i in range(floors)]
    ps = [f"p{i}" for i in range(1, passengers + 1)]
    init = [f"(above {fs[i]} {fs[j]})" for i in range(floors) for j in range(i + 1, floors)]
    init.append(f"(lift-at {fs[0]})")
    for p in ps:
        origin, destin = rng.sample(fs, 2)
        init += [f"(origin {p} {origin})", f"(destin {p} {destin})"]
    name = f"miconic-{floors}-{passengers}-{seed}"
    return Instance(name, "miconic", MICONIC, _problem(
        name, "miconic", f"{' '.join(fs)} - floor {' '.join(ps)} - passenger", init, [f"(served {p})" for p in ps]))


def corpus() -> list[Instance]:
    instances = [blocks(n, seed) for n in range(3, 9) for seed in (1, 2)]
    instances += [gripper(n) for n in range(1, 9)]
    instances += [hanoi(n) for n in range(3, 6)]
    instances += [logistics(2, 1), logistics(3, 2)]
    instances += [miconic(4, 2, 1), miconic(5, 3, 2), miconic(6, 4, 3)]
    return instances


def write(directory: str | Path, instances: list[Instance] | None = None) -> list[tuple[Instance, Path, Path]]:
    """Write every instance's domain and problem into ``directory``; the paths written."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for instance in instances if instances is not None else corpus():
        domain, problem = directory / f"{instance.name}-domain.pddl", directory / f"{instance.name}.pddl"
        domain.write_text(instance.domain)
        problem.write_text(instance.problem)
        written.append((instance, domain, problem))
    return written


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python benchmarks/pddl_corpus.py DIR")
    for _, _, problem in write(sys.argv[1]):
        print(problem)
