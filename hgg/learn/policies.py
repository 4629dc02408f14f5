"""Recurrent actor-critic policies for sb3-contrib's RecurrentPPO, with a fused training pass.

Table 5 of the paper: policy 90 -> recurrent 42 -> 20, value 90 -> recurrent 21 -> 5, tanh.
Here the first layer (10 x obs_dim = 90 units) is a features extractor
(:class:`TanhMlpFeatures`, one for the actor and one for the critic), the recurrent layer is
the policy's ``lstm_actor`` / ``lstm_critic`` and the last layer comes from ``net_arch``.

Why a subclass: sb3-contrib's :class:`RecurrentActorCriticPolicy` runs its recurrent layer one
time step at a time whenever any sequence of a minibatch begins an episode, which is almost
always. Its rollout buffer, though, cuts sequences at episode starts (and where the env
changes), so inside a padded minibatch an episode can only begin at the first step of a
sequence. Zeroing the initial state of those sequences and making one recurrent call over the
whole padded sequence is then the same computation. :meth:`FusedRecurrentPolicy._process_sequence`
does that, and falls back to the step-by-step loop when an episode start is found anywhere
else, so it is exact for any input.

The training pass (:meth:`FusedRecurrentPolicy.evaluate_actions`) goes one step further: the
buffer pads every sequence to the longest one of the minibatch (about half of the padded
batch is padding with 64 x 256 rollouts), and on CPU the recurrent layer's cost grows with
the padded size. Sequences are sorted by length and the time axis cut into a few segments,
each run only for the sequences still going, with their state carried over. The valid steps
get the same recurrence; the padded ones (masked out of the loss) get zeros.

Both classes take the stock keyword arguments plus ``critic_hidden_size`` (the critic's
recurrent width, e.g. 21 for Table 5; default: the actor's ``lstm_hidden_size``). The stock
rollout buffer stores one state width for actor and critic, so a narrower critic state is
kept zero-padded to the actor's width there and sliced on use.

Select them in a zoo config by dotted path::

    policy: hgg.learn.policies.FusedLstmPolicy   # or hgg.learn.policies.FusedGruPolicy
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import torch as th
from sb3_contrib.common.recurrent.policies import RecurrentActorCriticPolicy
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

from hgg.common.dotted import import_dotted

__all__ = [
    "FusedGruPolicy",
    "FusedLstmPolicy",
    "FusedRecurrentPolicy",
    "TanhMlpFeatures",
    "resolve_policy_kwargs",
    "table5_policy_kwargs",
]

#: activation names a config may use for ``activation_fn``
ACTIVATIONS: dict[str, type[nn.Module]] = {
    "tanh": nn.Tanh,
    "relu": nn.ReLU,
    "elu": nn.ELU,
    "leaky_relu": nn.LeakyReLU,
    "identity": nn.Identity,
}


def resolve_policy_kwargs(kwargs: dict[str, Any]) -> dict[str, Any]:
    """Turn the plain-data entries of a config's ``policy_kwargs`` into Python objects.

    ``activation_fn`` may be an activation name (``"tanh"``) or a dotted class path;
    ``features_extractor_class`` a dotted path or ``"TanhMlpFeatures"``. Other entries pass
    through. The input is not modified.

    Raises:
        ValueError: unknown activation name.
        ImportError: a dotted path that cannot be imported.
    """
    out = dict(kwargs)
    act = out.get("activation_fn")
    if isinstance(act, str):
        if act.lower() in ACTIVATIONS:
            out["activation_fn"] = ACTIVATIONS[act.lower()]
        elif "." in act:
            out["activation_fn"] = import_dotted(act)
        else:
            raise ValueError(
                f"key policy_kwargs.activation_fn: unknown activation {act!r} "
                f"(one of {sorted(ACTIVATIONS)} or a dotted class path)"
            )
    fe = out.get("features_extractor_class")
    if isinstance(fe, str):
        out["features_extractor_class"] = (
            TanhMlpFeatures if fe == "TanhMlpFeatures" else import_dotted(fe)
        )
    return out


class TanhMlpFeatures(BaseFeaturesExtractor):
    """One dense tanh layer in front of the recurrent layer (Table 5's first layer).

    Args:
        observation_space: a flat Box space.
        features_dim: number of units; ``None`` gives 10 x obs_dim as the paper (90 for 9).
    """

    def __init__(self, observation_space: gym.spaces.Box, features_dim: int | None = None) -> None:
        n_in = int(gym.spaces.flatdim(observation_space))
        n_out = int(features_dim) if features_dim is not None else 10 * n_in
        super().__init__(observation_space, n_out)
        self.net = nn.Sequential(nn.Flatten(), nn.Linear(n_in, n_out), nn.Tanh())

    def forward(self, observations: th.Tensor) -> th.Tensor:
        return self.net(observations)


class _SplitMlpExtractor(nn.Module):
    """Post-recurrent layers when actor and critic recurrent widths differ.

    Same attribute names and layout as SB3's ``MlpExtractor`` (``policy_net``, ``value_net``,
    ``latent_dim_pi``, ``latent_dim_vf``), but each branch has its own input width.
    """

    def __init__(
        self, dim_pi: int, dim_vf: int, net_arch: Any, activation_fn: type[nn.Module]
    ) -> None:
        super().__init__()
        if isinstance(net_arch, dict):
            pi_dims, vf_dims = list(net_arch.get("pi", [])), list(net_arch.get("vf", []))
        else:
            pi_dims = vf_dims = list(net_arch or [])
        layers_pi: list[nn.Module] = []
        layers_vf: list[nn.Module] = []
        last = dim_pi
        for d in pi_dims:
            layers_pi += [nn.Linear(last, d), activation_fn()]
            last = d
        self.latent_dim_pi = last
        last = dim_vf
        for d in vf_dims:
            layers_vf += [nn.Linear(last, d), activation_fn()]
            last = d
        self.latent_dim_vf = last
        self.policy_net = nn.Sequential(*layers_pi)
        self.value_net = nn.Sequential(*layers_vf)

    def forward(self, features: th.Tensor) -> tuple[th.Tensor, th.Tensor]:  # pragma: no cover
        raise RuntimeError("use forward_actor / forward_critic (the widths differ)")

    def forward_actor(self, features: th.Tensor) -> th.Tensor:
        return self.policy_net(features)

    def forward_critic(self, features: th.Tensor) -> th.Tensor:
        return self.value_net(features)


class FusedRecurrentPolicy(RecurrentActorCriticPolicy):
    """sb3-contrib's recurrent actor-critic with a fused (whole-sequence) recurrent pass.

    Args:
        *args: as :class:`RecurrentActorCriticPolicy`.
        critic_hidden_size: recurrent width of the critic; ``None``: ``lstm_hidden_size``.
            Needs ``enable_critic_lstm=True`` (the default) when different.
        **kwargs: as :class:`RecurrentActorCriticPolicy`.
    """

    #: recurrent module class used for actor and critic
    rnn_class: type[nn.Module] = nn.LSTM
    #: marks policies that accept ``critic_hidden_size`` (checked by :mod:`hgg.learn.config`)
    critic_hidden_size_ok = True

    def __init__(self, *args: Any, critic_hidden_size: int | None = None, **kwargs: Any) -> None:
        kwargs = resolve_policy_kwargs(kwargs)
        lstm_hidden = int(kwargs.get("lstm_hidden_size", 256))
        self.critic_hidden_size = (
            lstm_hidden if critic_hidden_size is None else int(critic_hidden_size)
        )
        if self.critic_hidden_size < 1 or self.critic_hidden_size > lstm_hidden:
            raise ValueError(
                f"critic_hidden_size must be in [1, lstm_hidden_size={lstm_hidden}], "
                f"got {critic_hidden_size}"
            )
        super().__init__(*args, **kwargs)
        rebuild = False
        if self.rnn_class is not nn.LSTM:
            self.lstm_actor = self._make_rnn(self.lstm_actor.hidden_size)  # type: ignore[assignment]
            rebuild = True
        if self.critic_hidden_size != lstm_hidden or self.rnn_class is not nn.LSTM:
            if self.lstm_critic is None:
                raise ValueError(
                    "critic_hidden_size and GRU policies need a separate critic recurrent "
                    "layer (enable_critic_lstm=True, shared_lstm=False)"
                )
            self.lstm_critic = self._make_rnn(self.critic_hidden_size)  # type: ignore[assignment]
            rebuild = True
        if rebuild:
            # The parent built its optimizer over the replaced modules: build it again.
            self.optimizer = self.optimizer_class(  # type: ignore[call-arg]
                self.parameters(), lr=self._initial_lr, **self.optimizer_kwargs
            )

    def _build(self, lr_schedule: Any) -> None:
        self._initial_lr = float(lr_schedule(1))
        super()._build(lr_schedule)

    def _make_rnn(self, hidden_size: int) -> nn.Module:
        return self.rnn_class(
            self.features_dim,
            hidden_size,
            num_layers=self.lstm_actor.num_layers,
            **self.lstm_kwargs,
        )

    def _build_mlp_extractor(self) -> None:
        if self.critic_hidden_size == self.lstm_output_dim:
            super()._build_mlp_extractor()
            return
        self.mlp_extractor = _SplitMlpExtractor(  # type: ignore[assignment]
            self.lstm_output_dim, self.critic_hidden_size, self.net_arch, self.activation_fn
        ).to(self.device)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            lstm_hidden_size=self.lstm_output_dim,
            n_lstm_layers=self.lstm_actor.num_layers,
            shared_lstm=self.shared_lstm,
            enable_critic_lstm=self.enable_critic_lstm,
            lstm_kwargs=self.lstm_kwargs,
            critic_hidden_size=self.critic_hidden_size,
        )
        return data

    # -- the recurrent pass -----------------------------------------------------------------
    def _rnn(
        self, rnn: nn.Module, x: th.Tensor, state: tuple[th.Tensor, th.Tensor]
    ) -> tuple[th.Tensor, tuple[th.Tensor, th.Tensor]]:
        """One recurrent call on (L, n_seq, F) from ``state`` (each (layers, n_seq, width))."""
        hs = rnn.hidden_size
        h0 = state[0][..., :hs]
        if isinstance(rnn, nn.LSTM):
            out, (h, c) = rnn(x, (h0, state[1][..., :hs]))
        else:
            out, h = rnn(x, h0)
            c = th.zeros_like(h)
        return out, (h, c)

    def _process_sequence(  # type: ignore[override]
        self,
        features: th.Tensor,
        lstm_states: tuple[th.Tensor, th.Tensor],
        episode_starts: th.Tensor,
        lstm: nn.Module,
    ) -> tuple[th.Tensor, tuple[th.Tensor, th.Tensor]]:
        """Recurrent layer over padded sequences, fused when exact.

        Args:
            features: (n_seq * L, F) inputs, sequence-major as the rollout buffer pads them.
            lstm_states: (h, c), each (layers, n_seq, width); width may exceed the module's
                hidden size (zero-padded critic state), the extra columns are ignored.
            episode_starts: (n_seq * L,) 1.0 where an episode begins (state reset to zero).
            lstm: the recurrent module (LSTM or GRU).

        Returns:
            Outputs (n_seq * L, hidden) and the final (h, c), padded back to ``width``.
        """
        n_seq = lstm_states[0].shape[1]
        width = lstm_states[0].shape[2]
        x = features.reshape((n_seq, -1, lstm.input_size)).swapaxes(0, 1)  # type: ignore[arg-type]
        starts = episode_starts.reshape((n_seq, -1)).swapaxes(0, 1)
        if starts.shape[0] > 1 and bool(th.any(starts[1:] != 0.0)):
            # An episode begins inside a sequence: step through it (the stock path).
            outs = []
            state = lstm_states
            for x_t, s_t in zip(x, starts, strict=True):
                keep = (1.0 - s_t).view(1, n_seq, 1)
                o, state = self._rnn(lstm, x_t.unsqueeze(0), (keep * state[0], keep * state[1]))
                outs.append(o)
            out = th.cat(outs)
            h, c = state
        else:
            keep = (1.0 - starts[0]).view(1, n_seq, 1)
            out, (h, c) = self._rnn(lstm, x, (keep * lstm_states[0], keep * lstm_states[1]))
        out = th.flatten(out.transpose(0, 1), start_dim=0, end_dim=1)
        if h.shape[2] < width:
            pad = (0, width - h.shape[2])
            h, c = nn.functional.pad(h, pad), nn.functional.pad(c, pad)
        return out, (h, c)


    # -- training pass without the padding ------------------------------------------------
    #: time segments of the length-bucketed training pass (1: one call over the padded batch)
    n_length_buckets: int = 4

    def _bucketed_sequence(
        self,
        features: th.Tensor,
        state: tuple[th.Tensor, th.Tensor],
        keep: th.Tensor,
        rnn: nn.Module,
        order: th.Tensor,
        inverse: th.Tensor,
        bounds: list[tuple[int, int, int]],
        seq_len: int,
    ) -> th.Tensor:
        """Recurrent pass over sequences sorted by length, skipping most of the padding.

        The time axis is cut into a few segments; each segment runs only the sequences that
        are still going at its start (a prefix, as they are sorted longest first), carrying
        their state from the previous segment. Valid steps see exactly the recurrence of
        the padded call; steps past a sequence's end give zeros (they are masked in the loss).
        """
        n_seq = order.shape[0]
        x = features.reshape((n_seq, seq_len, rnn.input_size))[order]  # type: ignore[arg-type]
        x = x.transpose(0, 1)
        s = (keep * state[0])[:, order], (keep * state[1])[:, order]
        outs = []
        for t0, t1, n in bounds:
            o, s = self._rnn(rnn, x[t0:t1, :n], (s[0][:, :n], s[1][:, :n]))
            outs.append(nn.functional.pad(o, (0, 0, 0, n_seq - n)))
        out = th.cat(outs)
        if out.shape[0] < seq_len:
            out = nn.functional.pad(out, (0, 0, 0, 0, 0, seq_len - out.shape[0]))
        out = out[:, inverse].transpose(0, 1)
        return th.flatten(out, start_dim=0, end_dim=1)

    def evaluate_actions(  # type: ignore[override]
        self, obs: th.Tensor, actions: th.Tensor, lstm_states: Any, episode_starts: th.Tensor
    ) -> tuple[th.Tensor, th.Tensor, th.Tensor | None]:
        """As the parent, but the recurrent layers skip the minibatch's padding.

        The rollout buffer pads each sequence at its end with all-zero observations; a real
        (normalised) observation is never exactly all zeros, so the trailing all-zero rows
        of each sequence give its length. Falls back to the parent's computation (with the
        fused :meth:`_process_sequence`) for inputs that do not have this layout.
        """
        n_seq = lstm_states.pi[0].shape[1]
        if (
            self.n_length_buckets <= 1
            or not isinstance(obs, th.Tensor)
            or obs.dim() != 2
            or obs.shape[0] % n_seq
            or self.lstm_critic is None
        ):
            return super().evaluate_actions(obs, actions, lstm_states, episode_starts)
        seq_len = obs.shape[0] // n_seq
        starts = episode_starts.reshape((n_seq, seq_len))
        if seq_len == 1 or bool(th.any(starts[:, 1:] != 0.0)):
            return super().evaluate_actions(obs, actions, lstm_states, episode_starts)
        valid = (obs.reshape(n_seq, seq_len, -1) != 0).any(dim=2)
        steps = th.arange(1, seq_len + 1, device=obs.device)
        lengths = (valid * steps).amax(dim=1).clamp(min=1)
        order = th.argsort(lengths, descending=True, stable=True)
        inverse = th.argsort(order)
        ls = lengths[order]
        l_max = int(ls[0])
        cuts = {l_max}
        for q in range(1, self.n_length_buckets):
            cuts.add(int(ls[min(n_seq - 1, (q * n_seq) // self.n_length_buckets)]))
        edges = [0] + sorted(c for c in cuts if 0 < c <= l_max)
        bounds = [(t0, t1, int((ls > t0).sum())) for t0, t1 in zip(edges[:-1], edges[1:], strict=True)]
        keep = (1.0 - starts[:, 0]).view(1, n_seq, 1)

        features = self.extract_features(obs)
        pi_f: Any
        vf_f: Any
        pi_f, vf_f = (features, features) if self.share_features_extractor else features
        latent_pi = self._bucketed_sequence(
            pi_f, lstm_states.pi, keep, self.lstm_actor, order, inverse, bounds, seq_len
        )
        latent_vf = self._bucketed_sequence(
            vf_f, lstm_states.vf, keep, self.lstm_critic, order, inverse, bounds, seq_len
        )
        latent_pi = self.mlp_extractor.forward_actor(latent_pi)
        latent_vf = self.mlp_extractor.forward_critic(latent_vf)
        distribution = self._get_action_dist_from_latent(latent_pi)
        log_prob = distribution.log_prob(actions)
        values = self.value_net(latent_vf)
        return values, log_prob, distribution.entropy()


class FusedLstmPolicy(FusedRecurrentPolicy):
    """LSTM actor and critic (sb3-contrib's layout), fused training pass."""

    rnn_class = nn.LSTM


class FusedGruPolicy(FusedRecurrentPolicy):
    """GRU actor and critic, as the paper's network; the cell-state slot is kept at zero."""

    rnn_class = nn.GRU


def table5_policy_kwargs(obs_dim: int = 9, act_dim: int = 2) -> dict[str, Any]:
    """Policy keyword arguments for the Table 5 network.

    hid1 = 10 x obs_dim, hid3 = 10 x act_dim, hid2 = sqrt(hid1 x hid3); critic: hid2 / 2
    recurrent and 5 dense units, tanh everywhere.

    Args:
        obs_dim: observation size (9).
        act_dim: action size (2).
    """
    hid1, hid3 = 10 * obs_dim, 10 * act_dim
    hid2 = int((hid1 * hid3) ** 0.5)
    return {
        "features_extractor_class": TanhMlpFeatures,
        "features_extractor_kwargs": {"features_dim": hid1},
        "share_features_extractor": False,
        "lstm_hidden_size": hid2,
        "critic_hidden_size": hid2 // 2,
        "net_arch": {"pi": [hid3], "vf": [5]},
        "activation_fn": nn.Tanh,
    }
