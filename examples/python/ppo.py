"""PPO in PyTorch on mapless.VectorEnv, in the style of CleanRL's single-file agents.

Every robot of every environment is a sample of one shared policy (the robots of a team act on
their own states, as the agents do). The defaults learn the simple room in about 20 s here (torch
on OpenBLAS, libopenblas0-pthread; Debian's reference BLAS is five times slower):

    PYTHONPATH=build/python /usr/bin/python3 examples/python/ppo.py \
        --config deploy/experiments/simple_room.pbtxt --steps 600000 --out runs/ppo_room.ckpt

It ends with a greedy evaluation and writes the actor as a checkpoint the C++ agents and
`mapless eval --policy 0=runs/ppo_room.ckpt` run (mapless.Policy.save_mlp).
The algorithm is the trainer's (docs/training.md): separate actor and critic MLPs with tanh
hidden layers, orthogonal initialisation, clipped surrogate and value losses, entropy bonus,
GAE, per-minibatch advantage normalisation, Adam with eps 1e-5, the gradient norm clipped per
network, a linearly annealed learning rate, and a truncated episode bootstrapped from its final
observation.
"""

import argparse
import time

import numpy as np
import torch
from torch import nn

import mapless


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--config", default="deploy/experiments/simple_room.pbtxt", help="experiment file")
    p.add_argument("--robots", type=int, default=None, help="team size (default: the experiment's)")
    p.add_argument("--steps", type=int, default=600_000, help="environment steps to train for (one per robot and step)")
    p.add_argument("--envs", type=int, default=16, help="environments stepped together")
    p.add_argument("--rollout", type=int, default=128, help="steps per environment between updates")
    p.add_argument("--epochs", type=int, default=4)
    p.add_argument("--minibatches", type=int, default=4)
    p.add_argument("--lr", type=float, default=2.5e-3)
    p.add_argument("--gamma", type=float, default=0.99)
    p.add_argument("--gae-lambda", type=float, default=0.95)
    p.add_argument("--clip", type=float, default=0.2)
    p.add_argument("--vf-coef", type=float, default=0.5)
    p.add_argument("--ent-coef", type=float, default=0.01)
    p.add_argument("--max-grad-norm", type=float, default=0.5)
    p.add_argument("--hidden", type=int, default=64)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--threads", type=int, default=1, help="threads stepping the environments")
    p.add_argument("--eval-episodes", type=int, default=50, help="greedy episodes at the end")
    p.add_argument("--out", default=None, help="where to write the actor as a mapless checkpoint")
    a = p.parse_args(argv)
    if a.steps <= 0 or a.envs <= 0 or a.rollout <= 0 or a.minibatches <= 0:
        p.error("--steps, --envs, --rollout and --minibatches must be positive")
    return a


def layer(n_in, n_out, gain):
    lin = nn.Linear(n_in, n_out)
    nn.init.orthogonal_(lin.weight, gain)
    nn.init.zeros_(lin.bias)
    return lin


def mlp(n_in, hidden, n_out, head_gain):
    return nn.Sequential(layer(n_in, hidden, np.sqrt(2)), nn.Tanh(), layer(hidden, hidden, np.sqrt(2)), nn.Tanh(),
                         layer(hidden, n_out, head_gain))


def masked(logits, mask):
    # As the agents mask: a large negative number on the moves the mask forbids.
    return logits - 1e8 * (1.0 - mask)


def train(env, a, log=print):
    """PPO on `env` (mapless.VectorEnv, or anything with its reset/step and arrays) for a.steps
    environment steps; returns (actor, env-steps/s)."""
    torch.manual_seed(a.seed)
    torch.set_num_threads(1)
    E, R, S = env.num_envs, env.num_robots, env.single_observation_space.shape[1]
    N = E * R  # samples per step
    actor, critic = mlp(S, a.hidden, mapless.NUM_ACTIONS, 0.01), mlp(S, a.hidden, 1, 1.0)
    actor_opt = torch.optim.Adam(actor.parameters(), lr=a.lr, eps=1e-5)
    critic_opt = torch.optim.Adam(critic.parameters(), lr=a.lr, eps=1e-5)
    T = a.rollout
    obs_buf = torch.zeros(T, N, S)
    mask_buf = torch.zeros(T, N, mapless.NUM_ACTIONS)
    act_buf = torch.zeros(T, N, dtype=torch.long)
    logp_buf, rew_buf, done_buf, val_buf = (torch.zeros(T, N) for _ in range(4))
    o, infos = env.reset(seed=a.seed)
    obs = torch.from_numpy(o.reshape(N, S).copy())
    mask = torch.from_numpy(infos["action_mask"].reshape(N, -1).astype(np.float32))
    updates = max(1, a.steps // (T * N))
    start, episodes, successes, returns, ep_return = time.time(), 0, [], [], np.zeros(E)
    for update in range(updates):
        frac = 1.0 - update / updates
        for opt in (actor_opt, critic_opt):
            opt.param_groups[0]["lr"] = frac * a.lr
        for t in range(T):
            obs_buf[t], mask_buf[t] = obs, mask
            with torch.no_grad():
                dist = torch.distributions.Categorical(logits=masked(actor(obs), mask))
                action = dist.sample()
                logp_buf[t], val_buf[t] = dist.log_prob(action), critic(obs).squeeze(-1)
            act_buf[t] = action
            o, r, term, trunc, infos = env.step(action.numpy().reshape(E, R))
            reward = torch.from_numpy(r.reshape(N).copy())
            ended = np.repeat(term | trunc, R)
            if trunc.any():
                # A cut episode is not a terminal state: bootstrap from its final observation.
                final = torch.from_numpy(infos["final_observation"].reshape(N, S).copy())
                with torch.no_grad():
                    v_final = critic(final).squeeze(-1)
                cut = torch.from_numpy(np.repeat(trunc, R))
                reward = reward + a.gamma * v_final * cut
            rew_buf[t], done_buf[t] = reward, torch.from_numpy(ended.astype(np.float32))
            ep_return += r.sum(axis=1)
            for e in np.flatnonzero(term | trunc):
                episodes += 1
                successes.append(bool(infos["success"][e]))
                returns.append(ep_return[e])
                ep_return[e] = 0
            obs = torch.from_numpy(o.reshape(N, S).copy())
            mask = torch.from_numpy(infos["action_mask"].reshape(N, -1).astype(np.float32))
        with torch.no_grad():
            next_value = critic(obs).squeeze(-1)
            adv = torch.zeros(T, N)
            last = torch.zeros(N)
            for t in reversed(range(T)):
                nv = next_value if t == T - 1 else val_buf[t + 1]
                nonterminal = 1.0 - done_buf[t]
                delta = rew_buf[t] + a.gamma * nv * nonterminal - val_buf[t]
                last = delta + a.gamma * a.gae_lambda * nonterminal * last
                adv[t] = last
            ret = adv + val_buf
        b_obs, b_mask, b_act = obs_buf.reshape(-1, S), mask_buf.reshape(-1, mapless.NUM_ACTIONS), act_buf.reshape(-1)
        b_logp, b_adv, b_ret, b_val = logp_buf.reshape(-1), adv.reshape(-1), ret.reshape(-1), val_buf.reshape(-1)
        batch = T * N
        size = batch // a.minibatches
        for _ in range(a.epochs):
            order = torch.randperm(batch)
            for k in range(a.minibatches):
                idx = order[k * size:(k + 1) * size]
                dist = torch.distributions.Categorical(logits=masked(actor(b_obs[idx]), b_mask[idx]))
                ratio = (dist.log_prob(b_act[idx]) - b_logp[idx]).exp()
                mb_adv = (b_adv[idx] - b_adv[idx].mean()) / (b_adv[idx].std() + 1e-8)
                pg_loss = torch.max(-mb_adv * ratio, -mb_adv * ratio.clamp(1 - a.clip, 1 + a.clip)).mean()
                actor_loss = pg_loss - a.ent_coef * dist.entropy().mean()
                v = critic(b_obs[idx]).squeeze(-1)
                v_clipped = b_val[idx] + (v - b_val[idx]).clamp(-a.clip, a.clip)
                v_loss = 0.5 * torch.max((v - b_ret[idx]) ** 2, (v_clipped - b_ret[idx]) ** 2).mean()
                actor_opt.zero_grad()
                critic_opt.zero_grad()
                (actor_loss + a.vf_coef * v_loss).backward()
                nn.utils.clip_grad_norm_(actor.parameters(), a.max_grad_norm)
                nn.utils.clip_grad_norm_(critic.parameters(), a.max_grad_norm)
                actor_opt.step()
                critic_opt.step()
        if (update + 1) % max(1, updates // 10) == 0 or update + 1 == updates:
            done_steps = (update + 1) * T * N
            recent = successes[-50:]
            log(f"steps {done_steps}  {done_steps / (time.time() - start):.0f} env-steps/s  episodes {episodes}  "
                f"success(50) {np.mean(recent) if recent else 0:.2f}  return(50) {np.mean(returns[-50:]) if returns else 0:.1f}")
    train_time = time.time() - start
    return actor, updates * T * N / train_time


def main():
    a = parse_args()
    env = mapless.VectorEnv(a.config, num_envs=a.envs, robots=a.robots, seed=a.seed, threads=a.threads)
    E, R, S = env.num_envs, env.num_robots, env.single_observation_space.shape[1]
    N = E * R
    start = time.time()
    actor, rate = train(env, a, log=lambda line: print(line, flush=True))
    train_time = time.time() - start
    # Greedy evaluation: the most likely allowed move, as `mapless eval --greedy` takes it.
    o, infos = env.reset(seed=a.seed + 1000)
    ended, wins = 0, 0
    for _ in range(100_000):
        with torch.no_grad():
            x = torch.from_numpy(o.reshape(N, S).copy())
            m = torch.from_numpy(infos["action_mask"].reshape(N, -1).astype(np.float32))
            action = masked(actor(x), m).argmax(-1)
        o, r, term, trunc, infos = env.step(action.numpy().reshape(E, R))
        for e in np.flatnonzero(term | trunc):
            ended += 1
            wins += bool(infos["success"][e])
        if ended >= a.eval_episodes:
            break
    print(f"trained {a.steps // (a.rollout * N) * a.rollout * N} env steps in {train_time:.1f} s ({rate:.0f} env-steps/s); "
          f"greedy evaluation: success {wins / max(1, ended):.2f} over {ended} episodes")
    if a.out:
        linears = [m for m in actor if isinstance(m, nn.Linear)]
        mapless.Policy.save_mlp(a.out, [(l.weight.detach().numpy(), l.bias.detach().numpy()) for l in linears],
                                experiment=a.config)
        print(f"wrote {a.out}: run it with mapless eval --config {a.config} --policy 0={a.out}")


if __name__ == "__main__":
    main()
