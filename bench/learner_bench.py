#!/usr/bin/python3
"""Baseline for learner_bench: the same Double DQN updates in Python with Debian's python3-torch
(the same LibTorch). Prints one line per configuration: "config=NAME updates_per_s=X".
Usage: learner_bench.py SECONDS THREADS"""
import math
import sys
import time

import torch
import torch.nn as nn
import torch.nn.functional as F


class QNet(nn.Module):
    def __init__(self, size, actions, recurrent, lstm_units, fc_units):
        super().__init__()
        self.conv1 = nn.Conv2d(3, 96, 7, stride=4)
        self.conv2 = nn.Conv2d(96, 64, 5)  # VALID, as PEDRA's C3F2 and the C++ network
        self.conv3 = nn.Conv2d(64, 64, 3, padding=1)
        with torch.no_grad():
            feat = self.features(torch.zeros(1, 3, size, size)).shape[1]
        self.recurrent = recurrent
        self.lstm = nn.LSTM(feat, lstm_units) if recurrent else None
        self.fc1 = nn.Linear(lstm_units if recurrent else feat, fc_units)
        self.fc2 = nn.Linear(fc_units, actions)

    def features(self, x):
        y = F.relu(F.max_pool2d(self.conv1(x), 3, 2))  # the same as ReLU then pool, as in C++
        y = F.relu(F.max_pool2d(self.conv2(y), 2, 2))
        return F.relu(self.conv3(y)).flatten(1)

    def forward(self, x, noise_std=0.0, grad_until=None):  # x [T, N, 3, S, S]
        T, N = x.shape[:2]
        grad_until = T if grad_until is None else grad_until
        f = self.features(x[:grad_until].flatten(0, 1))
        if grad_until < T:  # the last next-state frames only feed the argmax: no gradient
            with torch.no_grad():
                rest = self.features(x[grad_until:].flatten(0, 1))
            f = torch.cat([f, rest])
        if noise_std > 0:
            f = f + torch.randn_like(f) * noise_std
        f = f.view(T, N, -1)
        if self.recurrent:
            f, _ = self.lstm(f)
        return self.fc2(F.relu(self.fc1(f.flatten(0, 1)))).view(T, N, -1)


def preprocess(u8):  # [..., S, S, 3] uint8 -> standardised [..., 3, S, S]
    x = u8.permute(*range(u8.dim() - 3), -1, -3, -2).float()
    flat = x.reshape(-1, x.shape[-1] * x.shape[-2] * x.shape[-3])
    std = flat.std(1, unbiased=False, keepdim=True).clamp_min(1.0 / math.sqrt(flat.shape[1]))
    return ((flat - flat.mean(1, keepdim=True)) / std).reshape(x.shape)


def bench(name, recurrent, seq_len, noise, seconds, size=103, actions=25, batch=32):
    torch.manual_seed(0)
    online = QNet(size, actions, recurrent, 512, 1024)
    target = QNet(size, actions, recurrent, 512, 1024)
    target.load_state_dict(online.state_dict())
    opt = torch.optim.Adam(online.parameters(), lr=1e-4)
    T = seq_len + 1
    frames = torch.randint(0, 256, (T, batch, size, size, 3), dtype=torch.uint8)
    acts = torch.randint(0, actions, (seq_len, batch))
    rewards = torch.rand(seq_len, batch)
    terms = torch.zeros(seq_len, batch)
    mask = torch.ones(seq_len, batch)
    weights = torch.rand(batch)

    def update():
        x = preprocess(frames)
        q = online(x, noise, T - 1)
        q_sa = q[:T - 1].gather(2, acts.unsqueeze(2)).squeeze(2)
        with torch.no_grad():
            qt = target(x)[1:] if recurrent else target(x[1:])
            best = q[1:].argmax(-1, keepdim=True)
            y = rewards + 0.99 * (1 - terms) * qt.gather(-1, best).squeeze(-1)
        td = q_sa - y
        loss = (weights * ((td.pow(2) * mask).sum(0) / mask.sum(0))).mean()
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(online.parameters(), 10.0)
        opt.step()

    update()
    n, t0 = 0, time.time()
    while time.time() - t0 < seconds:
        update()
        n += 1
    print("config=%s updates_per_s=%.3f" % (name, n / (time.time() - t0)), flush=True)


if __name__ == "__main__":
    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 5.0
    torch.set_num_threads(int(sys.argv[2]) if len(sys.argv) > 2 else 1)
    bench("traditional", False, 1, 0.0, seconds)
    bench("improved_L1", True, 1, 0.1, seconds)
