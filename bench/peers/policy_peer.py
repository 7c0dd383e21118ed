#!/usr/bin/python3
"""PyTorch-Python peer of bench/policy_bench.cc: the same networks (LIBERO ResNet-T pieces, the
LOTUS skill policy and meta-controller), the same loss and optimiser, fed by a LIBERO/robomimic
style data pipeline (a Dataset whose __getitem__ slices one window out of numpy arrays, DataLoader
collation with num_workers=0, batched augmentation). Rollout: the same hierarchical inference over
20 envs with per-env cached token histories. Prints one JSON line {median, p25, p75} in samples/s
(env-steps/s for rollouts). Run with Debian's /usr/bin/python3 (python3-torch)."""
import argparse
import json
import math
import time
from collections import deque

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F


class Film(nn.Module):
    def __init__(self, cond, ch):
        super().__init__()
        self.ch = ch
        self.proj = nn.Linear(cond, 2 * ch)

    def forward(self, h, c):
        bg = self.proj(c)
        beta, gamma = bg[:, :self.ch], bg[:, self.ch:]
        if h.dim() == 4:
            beta, gamma = beta[..., None, None], gamma[..., None, None]
        return (1 + gamma) * h + beta


class BasicBlock(nn.Module):
    def __init__(self, i, o, s):
        super().__init__()
        self.conv1 = nn.Conv2d(i, o, 3, s, 1, bias=False)
        self.bn1 = nn.BatchNorm2d(o)
        self.conv2 = nn.Conv2d(o, o, 3, 1, 1, bias=False)
        self.bn2 = nn.BatchNorm2d(o)
        self.down = None
        if s != 1 or i != o:
            self.down = nn.Sequential(nn.Conv2d(i, o, 1, s, 0, bias=False), nn.BatchNorm2d(o))

    def forward(self, x):
        h = F.relu(self.bn1(self.conv1(x)))
        h = self.bn2(self.conv2(h))
        return F.relu(h + (self.down(x) if self.down is not None else x))


def spatial_softmax(maps):
    n, k, h, w = maps.shape
    attn = torch.softmax(maps.reshape(n, k, h * w), -1).reshape(n, k, h, w)
    ys = torch.linspace(-1, 1, h)
    xs = torch.linspace(-1, 1, w)
    return torch.cat([(attn.sum(2) * xs).sum(-1), (attn.sum(3) * ys).sum(-1)], 1)


class ImageEncoder(nn.Module):
    def __init__(self, out, w1, w2, kp=32, cond=0):
        super().__init__()
        self.stem = nn.Conv2d(3, w1, 7, 2, 3, bias=False)
        self.stem_bn = nn.BatchNorm2d(w1)
        ins, outs, strides = [w1, w1, w1, w2], [w1, w1, w2, w2], [1, 1, 2, 1]
        self.blocks = nn.ModuleList([BasicBlock(ins[i], outs[i], strides[i]) for i in range(4)])
        self.films = nn.ModuleList([Film(cond, outs[i]) for i in range(4)]) if cond else None
        self.kp = nn.Conv2d(w2, kp, 1)
        self.proj = nn.Linear(2 * kp, out)

    def forward(self, x, c=None):
        h = F.max_pool2d(F.relu(self.stem_bn(self.stem(x))), 3, 2, 1)
        for i, b in enumerate(self.blocks):
            h = b(h)
            if self.films is not None:
                h = self.films[i](h, c)
        return self.proj(spatial_softmax(self.kp(h)))


def mlp(i, hidden, o, act=nn.ReLU):
    layers, d = [], i
    for h in hidden:
        layers += [nn.Linear(d, h), act()]
        d = h
    layers.append(nn.Linear(d, o))
    return nn.Sequential(*layers)


class ObsEncoder(nn.Module):
    def __init__(self, a, E, cond=0, eye=True, proprio_dim=8, low_dim=None, low_hidden=128):
        super().__init__()
        self.modality = a.modality
        w1, w2 = (16, 32) if a.encoder == 'slim' else (64, 128)
        self.proprio = nn.Linear(proprio_dim, E)
        self.register_buffer('pm', torch.zeros(proprio_dim))
        self.register_buffer('ps', torch.ones(proprio_dim))
        self.agent = self.eye = self.lin = None
        if a.modality == 'rgb':
            self.agent = ImageEncoder(E, w1, w2, 32, cond)
            self.eye = ImageEncoder(E, w1, w2, 32, cond) if eye else None
        else:
            d = low_dim if low_dim else (32 if a.modality == 'state' else 768)
            self.register_buffer('om', torch.zeros(d))
            self.register_buffer('os', torch.ones(d))
            self.lin = nn.Linear(d, low_hidden)
            self.lout = nn.Linear(low_hidden, E)
            self.film = Film(cond, low_hidden) if cond else None

    def forward(self, b, c=None):
        toks = []
        if self.agent is not None:
            toks.append(self.agent(b['agentview'], c))
        if self.eye is not None:
            toks.append(self.eye(b['eye_in_hand'], c))
        if self.lin is not None:
            h = F.relu(self.lin((b['low'] - self.om) / self.os))
            if self.film is not None:
                h = self.film(h, c)
            toks.append(self.lout(h))
        toks.append(self.proprio((b['proprio'] - self.pm) / self.ps))
        return torch.stack(toks, 1)


def time_encoding(L, E):
    i = torch.arange(0, E, 2, dtype=torch.float32)
    inv = torch.pow(torch.tensor(10.0), -i / E)
    ang = torch.arange(L, dtype=torch.float32)[:, None] * inv[None]
    return torch.cat([torch.sin(ang), torch.cos(ang)], 1)


class Block(nn.Module):
    def __init__(self, E, H=6, D=64, M=256, p=0.1):
        super().__init__()
        self.H, self.D, self.p = H, D, p
        self.ln1, self.ln2 = nn.LayerNorm(E), nn.LayerNorm(E)
        self.qkv = nn.Linear(E, 3 * H * D, bias=False)
        self.out = nn.Linear(H * D, E)
        self.fc1, self.fc2 = nn.Linear(E, M), nn.Linear(M, E)

    def forward(self, x, mask):
        b, s, _ = x.shape
        q, k, v = self.qkv(self.ln1(x)).reshape(b, s, 3, self.H, self.D).permute(2, 0, 3, 1, 4)
        a = torch.softmax(q @ k.transpose(-2, -1) / math.sqrt(self.D) + mask, -1) @ v
        h = x + F.dropout(self.out(a.permute(0, 2, 1, 3).reshape(b, s, -1)), self.p, self.training)
        return h + F.dropout(self.fc2(F.gelu(self.fc1(self.ln2(h)))), self.p, self.training)


class Transformer(nn.Module):
    def __init__(self, E, layers=4, H=6, D=64, M=256, p=0.1):
        super().__init__()
        self.blocks = nn.ModuleList([Block(E, H, D, M, p) for _ in range(layers)])
        self.ln = nn.LayerNorm(E)

    def forward(self, t):
        b, L, n, E = t.shape
        x = (t + time_encoding(L, E)[None, :, None]).reshape(b, L * n, E)
        step = torch.arange(L * n) // n
        mask = torch.zeros(L * n, L * n).masked_fill(~(step[None] <= step[:, None]), float('-inf'))
        for blk in self.blocks:
            x = blk(x, mask)
        return self.ln(x).reshape(b, L, n, E)


class GmmHead(nn.Module):
    def __init__(self, E, K=5, A=7, H=1024, layers=2):
        super().__init__()
        self.K, self.A = K, A
        # Linear(E, H) -> ReLU -> [Linear(H, H) -> ReLU] x (layers - 1) -> Linear(H, H)
        self.trunk = mlp(E, [H] * layers, H)
        self.mean, self.scale, self.logits = nn.Linear(H, K * A), nn.Linear(H, K * A), nn.Linear(H, K)

    def forward(self, x):
        h = self.trunk(x)
        sh = x.shape[:-1]
        return (torch.tanh(self.mean(h)).reshape(*sh, self.K, self.A),
                (F.softplus(self.scale(h)) + 1e-4).reshape(*sh, self.K, self.A), self.logits(h))


def gmm_log_prob(mu, sd, lg, a):
    z = (a.unsqueeze(-2) - mu) / sd
    comp = (-0.5 * z ** 2 - sd.log() - 0.5 * math.log(2 * math.pi)).sum(-1)
    return torch.logsumexp(torch.log_softmax(lg, -1) + comp, -1)


class SkillPolicy(nn.Module):
    """sizes (optional, --kind skills): a dict of network sizes (embed, layers, heads, head_dim, mlp,
    dropout, gmm_modes, gmm_hidden, gmm_layers, lowdim_hidden, subgoal_dim, proprio_dim, object_dim);
    with it the subgoal frame is also standardised by the observation encoder's statistics, as
    lotus's C++ SkillPolicy::encode_subgoal does. Without it: the paper-size network of --kind skill."""

    def __init__(self, a, E=64, sizes=None):
        super().__init__()
        s = sizes or {}
        E = s.get('embed', E)
        sd, hid = s.get('subgoal_dim', 64), s.get('lowdim_hidden', 128)
        pd, od = s.get('proprio_dim', 8), s.get('object_dim', 32)
        self.obs = ObsEncoder(a, E, proprio_dim=pd, low_dim=od if a.modality == 'state' else None, low_hidden=hid)
        w1, w2 = (16, 32) if a.encoder == 'slim' else (64, 128)
        if a.modality == 'rgb':
            self.sub = ImageEncoder(sd, w1, w2)
        else:
            self.sub = mlp(od + pd if a.modality == 'state' else 768, [hid, hid], sd)
        self.modality = a.modality
        self.norm_sub = sizes is not None
        self.sub_tok = nn.Linear(sd, E)
        self.tr = Transformer(E, s.get('layers', 4), s.get('heads', 6), s.get('head_dim', 64), s.get('mlp', 256),
                              s.get('dropout', 0.1))
        self.head = GmmHead(E, s.get('gmm_modes', 5), 7, s.get('gmm_hidden', 1024), s.get('gmm_layers', 2))

    def encode_subgoal(self, b):
        if self.modality == 'rgb':
            return self.sub(b['agentview'])
        low = b['low']
        if self.norm_sub:
            low = (low - self.obs.om) / self.obs.os
        if self.modality == 'state':
            pro = (b['proprio'] - self.obs.pm) / self.obs.ps if self.norm_sub else b['proprio']
            return self.sub(torch.cat([low, pro], 1))
        return self.sub(low)

    def decode(self, tokens, omega):
        b, L, _, E = tokens.shape
        g = self.sub_tok(omega).view(b, 1, 1, E).expand(b, L, 1, E)
        return self.head(self.tr(torch.cat([g, tokens], 2))[:, :, 0])


class MetaController(nn.Module):
    def __init__(self, a, K, E=64, lat=64):
        super().__init__()
        self.K = K
        self.obs = ObsEncoder(a, E, cond=768, eye=False)
        self.lang = nn.Linear(768, E)
        self.tr = Transformer(E)
        self.post = mlp(E + 64, [256, 256], 2 * lat, nn.LeakyReLU)
        self.skill = mlp(E, [300, 400], 20, nn.LeakyReLU)  # the state alone (meta.skill_head_latent=false)
        self.subgoal = mlp(E + lat, [300, 400], 64, nn.LeakyReLU)
        # policy.language.normalize: (x - mean) / scale before the FiLM layers and the language token
        self.register_buffer('lang_mean', torch.zeros(768))
        self.register_buffer('lang_scale', torch.ones(1))

    def encode(self, b, lang):
        lang = (lang - self.lang_mean) / self.lang_scale
        return torch.cat([self.obs(b, lang), self.lang(lang)[:, None]], 1)

    def heads(self, st, z):
        h = torch.cat([st, z], -1)
        lg = self.skill(st)
        lg = lg.masked_fill(torch.arange(20) >= self.K, float('-inf'))
        return lg, self.subgoal(h)


def augment(x, rng, shift=4, s=0.3, prob=0.9):
    b, m, _, h, w = x.shape
    pad = F.pad(x.reshape(b * m, 3, h, w), (shift,) * 4, mode='replicate').view(b, m, 3, h + 2 * shift, w + 2 * shift)
    crops = []
    for i in range(b):
        oy, ox = rng.integers(0, 2 * shift + 1, 2)
        crops.append(pad[i, :, :, oy:oy + h, ox:ox + w])
    x = torch.stack(crops)
    on = torch.from_numpy(rng.random(b) < prob)
    f = lambda: torch.where(on, torch.from_numpy(rng.uniform(1 - s, 1 + s, b)).float(), torch.ones(b)).view(b, 1, 1, 1, 1)
    br, co, sa = f(), f(), f()
    th = torch.where(on, torch.from_numpy(rng.uniform(-s, s, b)).float() * 2 * math.pi, torch.zeros(b))
    T = torch.tensor([[0.299, 0.587, 0.114], [0.596, -0.274, -0.322], [0.211, -0.523, 0.312]])
    Ti = torch.tensor([[1.0, 0.956, 0.621], [1.0, -0.272, -0.647], [1.0, -1.106, 1.703]])
    c, sn = torch.cos(th), torch.sin(th)
    R = torch.zeros(b, 3, 3)
    R[:, 0, 0] = 1
    R[:, 1, 1], R[:, 1, 2], R[:, 2, 1], R[:, 2, 2] = c, -sn, sn, c
    M = Ti @ R @ T
    gray = lambda t: (0.299 * t[:, :, 0] + 0.587 * t[:, :, 1] + 0.114 * t[:, :, 2]).unsqueeze(2)
    x = (x * br).clamp(0, 1)
    mean = gray(x).mean((2, 3, 4), keepdim=True)
    x = ((x - mean) * co + mean).clamp(0, 1)
    g = gray(x)
    x = (g + (x - g) * sa).clamp(0, 1)
    return torch.einsum('bij,bmjhw->bmihw', M, x).clamp(0, 1)


class WindowDataset(torch.utils.data.Dataset):
    """robomimic SequenceDataset style: one window per item, sliced from numpy arrays."""

    def __init__(self, arrays, windows, subgoal, meta):
        self.a, self.w, self.sg, self.meta = arrays, windows, subgoal, meta

    def __len__(self):
        return len(self.w)

    def __getitem__(self, i):
        idx = self.w[i]
        item = {'proprio': self.a['proprio'][idx], 'actions': self.a['actions'][idx]}
        for k in ('agentview', 'eye_in_hand', 'low'):
            if k in self.a and not (self.meta and k == 'eye_in_hand'):
                item[k] = self.a[k][idx]
        if self.meta:
            item['skill'] = self.a['skill'][idx]
            item['omega'] = self.a['omega'][idx]
            item['lang'] = self.a['lang'][idx]
        elif 'agentview' in self.a:
            item['sub_agentview'] = self.a['agentview'][self.sg[i]]
        else:
            item['sub_low'] = self.a['low'][self.sg[i]]
            item['sub_proprio'] = self.a['proprio'][self.sg[i]]
        return item


def to_images(u8):
    return u8.permute(0, 3, 1, 2).float().div(255.0)


def train_case(a):
    rng = np.random.default_rng(1)
    torch.manual_seed(1)
    N, T, B = 8 * 60, 10, a.batch
    arrays = {'proprio': rng.uniform(-1, 1, (N, 8)).astype(np.float32),
              'actions': rng.uniform(-1, 1, (N, 7)).astype(np.float32)}
    if a.modality == 'rgb':
        arrays['agentview'] = rng.integers(0, 256, (N, a.image_size, a.image_size, 3), dtype=np.uint8)
        arrays['eye_in_hand'] = rng.integers(0, 256, (N, a.image_size, a.image_size, 3), dtype=np.uint8)
    else:
        arrays['low'] = rng.uniform(-1, 1, (N, 32 if a.modality == 'state' else 768)).astype(np.float32)
    meta = a.kind == 'meta'
    stride = 5 if meta else 1
    windows = np.array([[d * 60 + min(t + j * stride, 59) for j in range(T)] for d in range(8) for t in range(60)])
    subgoal = np.array([d * 60 + min(59, min(t + T - 1, 59) + 30) for d in range(8) for t in range(60)])
    if meta:
        arrays['skill'] = rng.integers(0, 4, N)
        arrays['omega'] = rng.standard_normal((N, 64)).astype(np.float32)
        arrays['lang'] = rng.standard_normal((N, 768)).astype(np.float32)
        net = MetaController(a, 4)
    else:
        net = SkillPolicy(a)
    ds = WindowDataset(arrays, windows, subgoal, meta)
    loader = torch.utils.data.DataLoader(ds, batch_size=B, shuffle=True, num_workers=0, drop_last=True)
    opt = torch.optim.AdamW(net.parameters(), lr=1e-4, weight_decay=1e-4)
    it = iter(loader)
    rgb = a.modality == 'rgb'

    def step():
        nonlocal it
        try:
            batch = next(it)
        except StopIteration:
            it = iter(loader)
            batch = next(it)
        flat = lambda t: t.reshape(B * T, *t.shape[2:])
        obs = {'proprio': flat(batch['proprio'])}
        if rgb:
            obs['agentview'] = to_images(flat(batch['agentview']))
            if not meta:
                obs['eye_in_hand'] = to_images(flat(batch['eye_in_hand']))
                sub = {'agentview': to_images(batch['sub_agentview'])}
                allimg = torch.cat([obs['agentview'].view(B, T, 3, a.image_size, a.image_size),
                                    obs['eye_in_hand'].view(B, T, 3, a.image_size, a.image_size),
                                    sub['agentview'].view(B, 1, 3, a.image_size, a.image_size)], 1)
                allimg = augment(allimg, rng)
                obs['agentview'] = allimg[:, :T].reshape(B * T, 3, a.image_size, a.image_size)
                obs['eye_in_hand'] = allimg[:, T:2 * T].reshape(B * T, 3, a.image_size, a.image_size)
                sub['agentview'] = allimg[:, 2 * T]
            else:
                obs['agentview'] = augment(obs['agentview'].view(B, T, 3, a.image_size, a.image_size), rng).reshape(
                    B * T, 3, a.image_size, a.image_size)
        else:
            obs['low'] = flat(batch['low'])
            if not meta:
                sub = {'low': batch['sub_low'], 'proprio': batch['sub_proprio']}
        if meta:
            lang = flat(batch['lang'])
            tok = net.encode(obs, lang)
            st = net.tr(tok.view(B, T, *tok.shape[1:]))[:, :, 0]
            target = batch['omega']
            mu, lv = net.post(torch.cat([st, target], -1)).chunk(2, -1)
            lv = lv.clamp(-20, 10)
            z = mu + torch.exp(0.5 * lv) * torch.randn_like(mu)
            lg, sgp = net.heads(st, z)
            ce = -torch.log_softmax(lg, -1).gather(-1, batch['skill'].long()[..., None]).squeeze(-1).mean()
            kl = (-0.5 * (1 + lv - mu ** 2 - lv.exp()).sum(-1)).mean()
            loss = ce + F.mse_loss(sgp, target) + 4.0 * kl
        else:
            tok = net.obs(obs)
            omega = net.encode_subgoal({'agentview': sub.get('agentview'), 'low': sub.get('low'),
                                        'proprio': sub.get('proprio')} if not rgb else sub)
            mu, sd, lg = net.decode(tok.view(B, T, *tok.shape[1:]), omega)
            loss = -gmm_log_prob(mu, sd, lg, batch['actions']).mean()
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(net.parameters(), 100.0)
        opt.step()

    return timed(step, a.steps, B, warmup=2)


def skill_sizes(a):
    return {'embed': a.embed, 'layers': a.layers, 'heads': a.heads, 'head_dim': a.head_dim, 'mlp': a.mlp,
            'dropout': a.dropout, 'gmm_modes': a.gmm_modes, 'gmm_hidden': a.gmm_hidden, 'gmm_layers': a.gmm_layers,
            'lowdim_hidden': a.lowdim_hidden, 'subgoal_dim': a.subgoal_dim, 'proprio_dim': a.proprio_dim,
            'object_dim': a.object_dim}


def skills_case(a):
    """The skill phase of one lifelong stage, as the Python reference runs it: one skill policy after
    another, each a fresh network and AdamW trained a.epochs epochs over its own windows (a shuffled
    DataLoader, num_workers=0, the last batch short). One timed sample per repeat: the whole phase."""
    rng = np.random.default_rng(1)
    torch.manual_seed(1)
    parts = [int(x) for x in a.partitions.split(',') if x.strip()]
    if not parts or min(parts) <= 0:
        raise SystemExit('--partitions: positive window counts, comma-separated')
    N, T, B, hw = sum(parts), a.history, a.batch, a.image_size
    rgb = a.modality == 'rgb'
    arrays = {'proprio': rng.uniform(-1, 1, (N, a.proprio_dim)).astype(np.float32),
              'actions': rng.uniform(-1, 1, (N, 7)).astype(np.float32)}
    if rgb:
        arrays['agentview'] = rng.integers(0, 256, (N, hw, hw, 3), dtype=np.uint8)
        arrays['eye_in_hand'] = rng.integers(0, 256, (N, hw, hw, 3), dtype=np.uint8)
    else:
        arrays['low'] = rng.uniform(-1, 1, (N, a.object_dim if a.modality == 'state' else 768)).astype(np.float32)
    # One demo per skill, as long as that skill's window count: a window per frame, its T frames
    # clamped at the demo's end, its subgoal 30 frames past the window's end (clamped).
    datasets, o = [], 0
    for n in parts:
        w = np.array([[o + min(t + j, n - 1) for j in range(T)] for t in range(n)])
        sg = np.array([o + min(n - 1, min(t + T - 1, n - 1) + 30) for t in range(n)])
        datasets.append(WindowDataset(arrays, w, sg, False))
        o += n
    sizes = skill_sizes(a)

    def step(net, opt, batch):
        b = batch['actions'].shape[0]
        flat = lambda t: t.reshape(b * T, *t.shape[2:])
        obs = {'proprio': flat(batch['proprio'])}
        if rgb:
            allimg = torch.cat([to_images(flat(batch['agentview'])).view(b, T, 3, hw, hw),
                                to_images(flat(batch['eye_in_hand'])).view(b, T, 3, hw, hw),
                                to_images(batch['sub_agentview']).view(b, 1, 3, hw, hw)], 1)
            allimg = augment(allimg, rng)
            obs['agentview'] = allimg[:, :T].reshape(b * T, 3, hw, hw)
            obs['eye_in_hand'] = allimg[:, T:2 * T].reshape(b * T, 3, hw, hw)
            sub = {'agentview': allimg[:, 2 * T]}
        else:
            obs['low'] = flat(batch['low'])
            sub = {'low': batch['sub_low'], 'proprio': batch['sub_proprio']}
        tok = net.obs(obs)
        mu, sd, lg = net.decode(tok.view(b, T, *tok.shape[1:]), net.encode_subgoal(sub))
        loss = -gmm_log_prob(mu, sd, lg, batch['actions']).mean()
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(net.parameters(), a.grad_clip)
        opt.step()

    def fresh():
        net = SkillPolicy(a, sizes=sizes)
        net.train()
        return net, torch.optim.AdamW(net.parameters(), lr=a.lr, weight_decay=a.weight_decay)

    def loader(ds):
        return torch.utils.data.DataLoader(ds, batch_size=B, shuffle=True, num_workers=0)

    # Warm-up: a few steps of the first skill.
    net, opt = fresh()
    for i, batch in enumerate(loader(datasets[0])):
        if i == 3:
            break
        step(net, opt, batch)
    params = sum(p.numel() for p in net.parameters())

    rates = []
    for _ in range(a.repeats):
        t0 = time.perf_counter()
        for ds in datasets:
            net, opt = fresh()
            for _ in range(a.epochs):
                for batch in loader(ds):
                    step(net, opt, batch)
        rates.append(N * a.epochs / (time.perf_counter() - t0))
    s = sorted(rates)
    q = lambda f: s[int(f * (len(s) - 1) + 0.5)]
    return {'median': q(0.5), 'p25': q(0.25), 'p75': q(0.75), 'repeats': rates, 'samples': N * a.epochs,
            'params': params}


def rollout_case(a):
    torch.manual_seed(2)
    rng = np.random.default_rng(3)
    B, T, K = a.batch, 10, 3
    skills = [SkillPolicy(a).eval() for _ in range(K)]
    meta = MetaController(a, K).eval()
    lang = torch.randn(1, 768)
    hw = a.image_size
    obs_np = [{'proprio': np.full(8, 0.1, np.float32), 'low': np.full(32, 0.2, np.float32),
               'agentview': rng.integers(0, 256, (hw, hw, 3), dtype=np.uint8),
               'eye_in_hand': rng.integers(0, 256, (hw, hw, 3), dtype=np.uint8)} for _ in range(B)]
    meta_hist = [deque(maxlen=T) for _ in range(B)]
    skill_hist = [deque(maxlen=T) for _ in range(B)]
    cur = [-1] * B
    omega = [None] * B
    steps = [0] * B

    def batch_of(envs):
        b = {'proprio': torch.from_numpy(np.stack([obs_np[e]['proprio'] for e in envs]))}
        if a.modality == 'rgb':
            b['agentview'] = to_images(torch.from_numpy(np.stack([obs_np[e]['agentview'] for e in envs])))
            b['eye_in_hand'] = to_images(torch.from_numpy(np.stack([obs_np[e]['eye_in_hand'] for e in envs])))
        else:
            b['low'] = torch.from_numpy(np.stack([obs_np[e]['low'] for e in envs]))
        return b

    def stack_hist(hists):
        L = max(len(h) for h in hists)
        seqs = [torch.stack(list(h) + [h[-1]] * (L - len(h))) for h in hists]
        return torch.stack(seqs), torch.tensor([len(h) - 1 for h in hists])

    @torch.no_grad()
    def step():
        q = [e for e in range(B) if steps[e] % 5 == 0 or cur[e] < 0]
        if q:
            tok = meta.encode(batch_of(q), lang.expand(len(q), -1))
            for i, e in enumerate(q):
                meta_hist[e].append(tok[i])
            seq, last = stack_hist([meta_hist[e] for e in q])
            st = meta.tr(seq)[torch.arange(len(q)), last, 0]
            lg, sg = meta.heads(st, torch.randn(len(q), 64))
            k = lg.argmax(-1)
            for i, e in enumerate(q):
                if int(k[i]) != cur[e]:
                    skill_hist[e].clear()
                cur[e] = int(k[i])
                omega[e] = sg[i]
        actions = np.zeros((B, 7))
        for k in set(cur):
            envs = [e for e in range(B) if cur[e] == k]
            tok = skills[k].obs(batch_of(envs))
            for i, e in enumerate(envs):
                skill_hist[e].append(tok[i])
            seq, last = stack_hist([skill_hist[e] for e in envs])
            mu, sd, lg = skills[k].decode(seq, torch.stack([omega[e] for e in envs]))
            r = torch.arange(len(envs))
            mix = torch.distributions.Categorical(logits=lg[r, last])
            comp = torch.distributions.Independent(torch.distributions.Normal(mu[r, last], sd[r, last]), 1)
            actions[envs] = torch.distributions.MixtureSameFamily(mix, comp).sample().clamp(-1, 1).numpy()
        for e in range(B):
            steps[e] += 1
        return actions

    return timed(step, a.steps, B, warmup=12)


def timed(step, n, samples, warmup):
    for _ in range(warmup):
        step()
    rates = []
    for _ in range(n):
        t0 = time.perf_counter()
        step()
        rates.append(samples / (time.perf_counter() - t0))
    rates.sort()
    q = lambda f: rates[int(f * (len(rates) - 1) + 0.5)]
    return {'median': q(0.5), 'p25': q(0.25), 'p75': q(0.75)}


def main():
    p = argparse.ArgumentParser()
    p.add_argument('--case', default='')
    p.add_argument('--kind', choices=['skill', 'meta', 'rollout', 'skills'], required=True)
    p.add_argument('--modality', choices=['rgb', 'features', 'state'], required=True)
    p.add_argument('--encoder', choices=['resnet18', 'slim'], default='slim')
    p.add_argument('--image-size', type=int, default=0)
    p.add_argument('--batch', type=int, default=None, help='default 32; 64 for --kind skills')
    p.add_argument('--steps', type=int, default=10)
    p.add_argument('--threads', type=int, default=2)
    # --kind skills only: one stage's skill phase, its skills' window counts, epochs and network sizes.
    p.add_argument('--partitions', default='6673,2000,1710,1116,4250,2896,1200,2387')
    p.add_argument('--epochs', type=int, default=1)
    p.add_argument('--repeats', type=int, default=3)
    p.add_argument('--embed', type=int, default=64)
    p.add_argument('--layers', type=int, default=2)
    p.add_argument('--heads', type=int, default=4)
    p.add_argument('--head-dim', type=int, default=16)
    p.add_argument('--mlp', type=int, default=128)
    p.add_argument('--dropout', type=float, default=0.1)
    p.add_argument('--gmm-modes', type=int, default=5)
    p.add_argument('--gmm-hidden', type=int, default=256)
    p.add_argument('--gmm-layers', type=int, default=1)
    p.add_argument('--lowdim-hidden', type=int, default=128)
    p.add_argument('--subgoal-dim', type=int, default=64)
    p.add_argument('--history', type=int, default=10)
    p.add_argument('--proprio-dim', type=int, default=8)
    p.add_argument('--object-dim', type=int, default=32)
    p.add_argument('--lr', type=float, default=1e-3)
    p.add_argument('--weight-decay', type=float, default=1e-4)
    p.add_argument('--grad-clip', type=float, default=100.0)
    a = p.parse_args()
    if a.batch is None:
        a.batch = 64 if a.kind == 'skills' else 32
    if a.kind == 'skills' and a.modality == 'rgb' and a.image_size <= 0:
        a.image_size = 64
    torch.set_num_threads(a.threads)
    if a.kind == 'skills':
        r = skills_case(a)
    else:
        r = rollout_case(a) if a.kind == 'rollout' else train_case(a)
    r.update({'case': a.case, 'torch': torch.__version__, 'threads': torch.get_num_threads()})
    print(json.dumps(r))


if __name__ == '__main__':
    main()
