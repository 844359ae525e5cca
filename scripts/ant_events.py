#!/usr/bin/env python3
"""From a run's events.jsonl: flips and rightings of the ant, forward rollouts and how many reached
their goal (in more than 5 steps, from more than 1 m away), and the other event counts.

Usage: python3 scripts/ant_events.py RUN_DIR [RUN_DIR ...]   (docs/results.md, AntOpen)
"""
import json,math,sys,collections
for path in sys.argv[1:]:
    ev=[json.loads(l) for l in open(path+'/events.jsonl')]
    flips=[e['step'] for e in ev if e['event']=='env' and 'flipped' in e['env_event']]
    righted=[e['step'] for e in ev if e['event']=='env' and 'righted' in e['env_event']]
    resets=[e for e in ev if e['event'] in ('manual_reset','reset')]
    goal=None; start=None; out=[]
    for e in ev:
        if e['event']=='goal_selected': goal=(e['goal'],e['how'],e['step'])
        if e['event']=='phase_switch' and e['to']=='forward': start=e['state'][:2]; t0=e['step']
        if e['event']=='phase_switch' and e['from']=='forward' and goal and start:
            out.append((goal[2],math.dist(start,goal[0]),e['reason'],e['step']-t0))
    suc=[o for o in out if o[2]=='success']
    nontriv=[o for o in suc if o[3]>5]
    far=[o for o in suc if o[1]>1.0]
    kinds=collections.Counter(e['event'] for e in ev)
    print(path, 'flips', len(flips), flips[:6], 'righted', len(righted), '| rollouts', len(out), 'successes', len(suc), 'of which >5 steps', len(nontriv), 'from >1 m', len(far), '| events', {k:v for k,v in kinds.items() if k not in ('goal_selected','phase_switch','checkpoint','evaluation')})
