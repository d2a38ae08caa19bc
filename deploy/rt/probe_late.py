# deploy/rt/probe_late.py TRACE: for each "late" marker of wakeup_probe, the longest gap without
# any event on that CPU (a gap as long as the lateness: the timer interrupt was not delivered).
import re, sys, collections
# for each "late cpuN lat L us" marker of the probe: find the probe thread's last sched_waking before it
# and classify: timer irq late (gap in cpu's events before the waking) vs switch late (waking->switch)
line_re = re.compile(r'^\s*(.+)-(\d+)\s+\[(\d+)\]\s+(\S+)\s+([\d.]+): (\w+): (.*)$')
ev=[]
for l in open(sys.argv[1]):
    m=line_re.match(l)
    if m: ev.append((float(m.group(5)),int(m.group(3)),m.group(1).strip(),m.group(2),m.group(6),m.group(7)))
ev.sort(key=lambda e:e[0])
res=collections.Counter(); rows=[]
for i,(t,cpu,comm,pid,name,f) in enumerate(ev):
    if name!='tracing_mark_write' or 'late' not in f: continue
    lat=int(re.search(r'lat (\d+)',f).group(1))*1e-6; c=int(re.search(r'cpu(\d)',f).group(1))
    # events on that cpu within [t-lat-50us, t]
    a=t-lat-100e-6
    evc=[e for e in ev[max(0,i-4000):i] if e[1]==c and e[0]>=a]
    wk=[e for e in evc if e[4]=='sched_waking' and ('pid=%s '%pid) in e[5]]
    sw=[e for e in evc if e[4]=='sched_switch' and ('next_pid=%s '%pid) in e[5]]
    wake=wk[-1][0] if wk else None; swt=sw[-1][0] if sw else None
    # biggest gap between consecutive events on the cpu in the window
    ts=[a]+[e[0] for e in evc]; gaps=max((ts[k+1]-ts[k],ts[k]) for k in range(len(ts)-1)) if len(ts)>1 else (0,a)
    running=[e for e in evc if e[4]=='sched_switch']
    prev=running[-1][5] if running else ''
    rows.append((lat*1e6, (t-wake)*1e6 if wake else -1, (swt-wake)*1e6 if (wake and swt) else -1, gaps[0]*1e6, re.sub(r' prev_prio.*','',prev)))
rows.sort(reverse=True)
for r in rows[:25]: print("lat %5.0f  marker-waking %5.0f  waking->switch %5.0f  maxgap %5.0f  %s"%r)
big=[r for r in rows if r[0]>1000]
print("late >1ms:",len(big),"; with an event gap > 0.8*lat:",sum(1 for r in big if r[3]>0.8*r[0]))
