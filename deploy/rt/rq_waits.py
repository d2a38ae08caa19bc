# deploy/rt/rq_waits.py TRACE THRESHOLD_US: run-queue waits (wake-up -> on CPU) of stork threads
# longer than THRESHOLD_US, by what ran meanwhile: "stall" = no event on that CPU for most of the
# wait (the vCPU did not run), "rt X" = a FIFO thread, "normal X" = a normal task in the kernel.
import re, sys, collections
# wakeup->switch-in delay of stork threads, by CPU and by what was running; with max event gap on that CPU
tr=sys.argv[1]; thr=float(sys.argv[2])*1e-6
line_re = re.compile(r'^\s*(.+)-(\d+)\s+\[(\d+)\]\s+(\S+)\s+([\d.]+): (\w+): (.*)$')
ev=[]
for l in open(tr):
    m=line_re.match(l)
    if m: ev.append((float(m.group(5)),int(m.group(3)),m.group(1).strip(),m.group(2),m.group(6),m.group(7)))
ev.sort(key=lambda e:e[0])
pend={}; lastev={0:0,1:0}; maxgap={}
stats=collections.defaultdict(list); cause=collections.Counter(); causet=collections.Counter()
for t,cpu,comm,pid,name,f in ev:
    g=t-lastev[cpu]; lastev[cpu]=t
    for k in list(maxgap):
        if pend[k][1]==cpu: maxgap[k]=max(maxgap[k],g)
    if name=='sched_wakeup' and 'comm=stork-' in f:
        tp=re.search(r' pid=(\d+)',f).group(1); tc=int(re.search(r'target_cpu=(\d+)',f).group(1))
        pend[tp]=(t,tc,re.search(r'comm=(\S+)',f).group(1)); maxgap[tp]=0
    if name=='sched_switch':
        np_=re.search(r'next_pid=(\d+)',f).group(1)
        if np_ in pend:
            t0,tc,c=pend.pop(np_); gmax=maxgap.pop(np_); d=t-t0
            stats[(cpu,c)].append(d)
            if d>thr:
                prev=re.search(r'prev_comm=(\S+) prev_pid=\d+ prev_prio=(\d+)',f)
                pc=prev.group(1); pp=int(prev.group(2))
                kind=('stall' if gmax>0.7*d else ('rt '+pc if pp<100 else ('idle' if pc.startswith('swapper') else 'normal '+pc)))
                cause[(cpu,c+" <- "+kind)]+=1; causet[(cpu,c+" <- "+kind)]+=d
for k,v in sorted(stats.items()):
    v.sort(); n=len(v); print("cpu%d %-16s n %6d p50 %5.0f p99 %6.0f max %6.0f us"%(k[0],k[1],n,v[n//2]*1e6,v[int(.99*n)]*1e6,v[-1]*1e6))
print("waits > %.0f us by cause:"%(thr*1e6))
for k,v in cause.most_common(): print("  cpu%d %-45s %5d  total %7.0f us"%(k[0],k[1],v,causet[k]*1e6))
