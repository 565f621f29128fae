"""`--world gym:ENV_ID`: any installed Gymnasium environment, through a host of the task.

The mapping between the environment's spaces and the network's inputs and outputs is
declared by a *host* (`spec/worlds.md` section 4), never guessed: ``host.inputs`` are the
network's inputs, ``host.perceive(env, observation)`` computes them, and
``host.action(env, outputs)`` turns the outputs into an action, a list of actions (a
*skill*: several environment steps taken in one tick), or None (no step).  A program names
its host in a comment line ``# host: package.module:Class``; ``-W host=...`` overrides it,
and every other ``-W`` option goes to the host's constructor.

The adapter seeds the environment and its action space, sums the rewards, ends the episode
on ``terminated`` or ``truncated``, and saves and restores the environment by deep copy for
the planner (the environment itself is the forward model).
"""

from __future__ import annotations

import copy
import re
from typing import Any, Mapping

from bndsl import ir
from bndsl.runtime.worlds import WorldError, construct, import_module

INSTALL_HINT = "pip install 'bndsl[gym]'"
HOST_LINE = re.compile(r"^\s*#\s*host:\s*(\S+)\s*$", re.M)


def declared_host(network: ir.Network) -> str | None:
    """The ``# host: module:Class`` line of the network's source file, if any."""
    try:
        with open(network.source, encoding="utf-8") as handle:
            found = HOST_LINE.search(handle.read())
    except OSError:
        return None
    return found.group(1) if found else None


def load_host(target: str, network: ir.Network, options: dict[str, str]) -> Any:
    module_name, _, attribute = target.partition(":")
    if not module_name or not attribute:
        raise WorldError(f"host `{target}`: expected module:Class")
    try:
        module = import_module(module_name)
    except (ValueError, TypeError) as exc:           # a relative name such as `.x`
        raise WorldError(f"host `{target}`: cannot import `{module_name}` ({exc})") from None
    except ImportError as exc:
        missing = getattr(exc, "name", "") or ""
        hint = f"; {INSTALL_HINT}" if missing.split(".")[0] in ("gymnasium", "minigrid") else ""
        raise WorldError(f"host `{target}`: cannot import `{module_name}` ({exc}){hint}") from None
    factory = getattr(module, attribute, None) if attribute else None
    if not callable(factory):
        raise WorldError(f"host `{target}`: `{module_name}` has no class `{attribute or '?'}`")
    host = construct(factory, f"host {target}", network, options)
    if not isinstance(getattr(host, "inputs", None), Mapping) or not all(
            callable(getattr(host, method, None)) for method in ("perceive", "action")):
        raise WorldError(f"host `{target}` is not a host (a host has inputs, a mapping, and the methods "
                         "perceive(env, observation) and action(env, outputs): spec/worlds.md)")
    return host


def make_env(env_id: str):
    """``gymnasium.make(env_id)`` with RGB frames, or a `WorldError` with the install hint."""
    try:
        import gymnasium
    except ImportError:
        raise WorldError(f"gym:{env_id} needs Gymnasium, which is not installed: {INSTALL_HINT}") from None
    if env_id.startswith("MiniGrid"):
        try:                                  # registers the MiniGrid ids, whatever the host imports
            import minigrid  # noqa: F401
        except ImportError:
            raise WorldError(f"gym:{env_id} needs MiniGrid, which is not installed: {INSTALL_HINT}") from None
    try:
        return gymnasium.make(env_id, render_mode="rgb_array")
    except gymnasium.error.Error as exc:
        raise WorldError(f"gym:{env_id}: environment `{env_id}` is not installed or registered ({exc}); "
                         f"MiniGrid tasks come with {INSTALL_HINT}") from None


class GymWorld:
    """A Gymnasium environment driven through a host (see the module docstring)."""

    def __init__(self, env_id: str, network: ir.Network, host: str | None = None, **host_options: str):
        target = host or declared_host(network)
        if target is None:
            raise WorldError(f"gym:{env_id} needs a host for `{network.name}`: add a line `# host: module:Class` "
                             f"to the program or give -W host=module:Class")
        self.host = load_host(target, network, dict(host_options))
        self.env_id = env_id
        self.env = make_env(env_id)
        self.inputs: Mapping[str, Any] = self.host.inputs
        self.default_until = getattr(self.host, "default_until", None)
        self.observation: Any = None
        self.state_names: list[str] | None = None
        self.seed = 0
        self.reward = 0.0
        self.last_reward = 0.0
        self.steps = 0
        self.terminated = False
        self.truncated = False

    def reset(self, seed: int) -> None:
        self.seed = seed
        self.observation, _ = self.env.reset(seed=seed)
        self.env.action_space.seed(seed)
        self.reward = self.last_reward = 0.0
        self.steps = 0
        self.terminated = self.truncated = False
        reset = getattr(self.host, "reset", None)
        if reset is not None:
            reset(self.env)

    def observe(self) -> Mapping[str, Any]:
        return self.host.perceive(self.env, self.observation)

    def act(self, outputs: Mapping[str, Any]) -> None:
        if self.terminated or self.truncated:
            return
        actions = self.host.action(self.env, outputs)
        if actions is None:
            return
        self.last_reward = 0.0
        for action in actions if isinstance(actions, (list, tuple)) else [actions]:
            self.observation, reward, terminated, truncated, _ = self.env.step(action)
            self.steps += 1
            self.last_reward += float(reward)
            self.terminated, self.truncated = bool(terminated), bool(truncated)
            if self.terminated or self.truncated:
                break
        self.reward += self.last_reward

    def done(self) -> str | None:
        if self.terminated:
            return "terminated"
        return "truncated" if self.truncated else None

    def measures(self) -> dict[str, Any]:
        return {"reward": round(self.reward, 6), "env_steps": self.steps}

    def summary(self) -> dict[str, Any]:
        summary = {"env_id": self.env_id, "terminated": self.terminated, "truncated": self.truncated}
        describe = getattr(self.host, "summary", None)
        return summary | (describe(self.env) if describe is not None else {})

    def optimum(self) -> dict[str, Any] | None:
        """The host's optimum from the episode's start (a copy of the environment is reset
        with the episode's seed, so the live one is not touched)."""
        if getattr(self.host, "optimum", None) is None:
            return None
        env, host = copy.deepcopy((self.env, self.host))
        env.reset(seed=self.seed)
        if getattr(host, "reset", None) is not None:
            host.reset(env)
        return {"optimum": host.optimum(env)}

    # planning: the environment itself, deep-copied

    def _state_names(self) -> list[str]:
        """The environment's attributes that can change while it steps: everything but its
        spaces, spec and display (copying the spaces would double the cost of a snapshot)."""
        import gymnasium

        return [name for name, value in vars(self.env.unwrapped).items()
                if not isinstance(value, (gymnasium.spaces.Space, gymnasium.envs.registration.EnvSpec))
                and name not in ("window", "clock", "metadata")]

    def save(self) -> Any:
        env = vars(self.env.unwrapped)
        if self.state_names is None:
            self.state_names = self._state_names()
        return copy.deepcopy(({name: env[name] for name in self.state_names}, vars(self.host), self.observation,
                              self.reward, self.last_reward, self.steps, self.terminated, self.truncated))

    def restore(self, snapshot: Any) -> None:
        env, host, self.observation, self.reward, self.last_reward, self.steps, self.terminated, self.truncated = (
            copy.deepcopy(snapshot))
        vars(self.env.unwrapped).update(env)
        vars(self.host).clear()
        vars(self.host).update(host)

    def key(self) -> Any:
        key = getattr(self.host, "key", None)
        return None if key is None else key(self.env)

    # pictures and viewers

    def render(self) -> Any:
        return self.env.render()

    def scene(self) -> dict[str, Any]:
        scene = getattr(self.host, "scene", None)
        return {"kind": "gym", "env_id": self.env_id} | (scene(self.env) if scene is not None else {})

    def state(self) -> dict[str, Any]:
        state = getattr(self.host, "state", None)
        return ({"env_steps": self.steps, "reward": self.last_reward, "return": self.reward}
                | (state(self.env) if state is not None else {}))
