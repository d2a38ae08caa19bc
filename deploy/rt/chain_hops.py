# deploy/rt/chain_hops.py TRACE SIM_MAIN_TID SIM_COMMAND_LISTENER_TID WBC_MAIN_TID THRESHOLD_US:
# the per-tick command path from a trace of deploy/rt/trace.sh (docs/realtime.md "Interference"),
# split into the CPU 0 part, the wake-up of the simulator's listener and the listener -> main hop.
# The thread ids: the `sched_waking` pairs of a trace (who wakes whom once a tick).
import re, sys, collections, bisect
tr, simmain, simlis, wbcmain = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]; thr=float(sys.argv[5])
line_re = re.compile(r'^\s*(.+)-(\d+)\s+\[(\d+)\]\s+(\S+)\s+([\d.]+): (\w+): (.*)$')
ev=[]
for l in open(tr):
    m=line_re.match(l)
    if m: ev.append((float(m.group(5)),int(m.group(3)),m.group(2),m.group(6),m.group(7)))
ev.sort(key=lambda e:e[0])
T0=[];T4=[];S5=[];T5=[]
for t,cpu,pid,name,f in ev:
    if name=='sched_waking':
        tp=re.search(r'pid=(\d+)',f).group(1)
        if pid==simmain and 'comm=stork-estimator' in f: T0.append(t)
        if pid==wbcmain and tp==simlis: T4.append(t)
        if pid==simlis and tp==simmain: T5.append(t)
    if name=='sched_switch' and ('next_pid=%s '%simlis) in f: S5.append(t)
def nxt(arr,a):
    i=bisect.bisect_left(arr,a); return arr[i] if i<len(arr) else None
rows=[]
for a in T0:
    t4=nxt(T4,a); 
    if t4 is None: break
    s5=nxt(S5,t4); t5=nxt(T5,s5) if s5 else None
    if t5 is None: break
    rows.append(((t5-a)*1e6,(t4-a)*1e6,(s5-t4)*1e6,(t5-s5)*1e6))
def pct(v,q): v=sorted(v); return v[min(len(v)-1,int(q*len(v)))]
names=['total','cpu0 part (sensor->wbc wakes sim)','cpu1 wake of sim listener','sim listener->sim main']
for k in range(4):
    v=[r[k] for r in rows]; print("%-40s p50 %6.0f p99 %6.0f p99.9 %6.0f max %6.0f"%(names[k],pct(v,.5),pct(v,.99),pct(v,.999),max(v)))
slow=[r for r in rows if r[0]>thr]
print("slow >%.0f: %d; dominated by cpu0 part %d, cpu1 wake %d"%(thr,len(slow),sum(1 for r in slow if r[1]>r[2]),sum(1 for r in slow if r[2]>=r[1])))
