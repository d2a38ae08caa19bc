// deploy/rt/wakeup_probe.c: a cyclictest-like probe (docs/realtime.md "Interference"): one
// SCHED_FIFO thread per CPU (2 CPUs), absolute 1 ms clock_nanosleep, wake-up latency statistics;
// a wake-up > 400 us late is also written to the stork_rt trace instance's trace_marker when
// deploy/rt/trace.sh runs.  gcc -O2 -pthread -o /tmp/wakeup_probe deploy/rt/wakeup_probe.c
// usage: wakeup_probe [SECONDS=20] [PRIORITY=90]
#define _GNU_SOURCE
#include <pthread.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include <sys/mman.h>
#include <fcntl.h>
#include <unistd.h>
#include <string.h>
static int mfd=-1;
static int secs = 20, prio = 90;
static long long now(void){struct timespec t;clock_gettime(CLOCK_MONOTONIC,&t);return t.tv_sec*1000000000LL+t.tv_nsec;}
static void* run(void* a){ long cpu=(long)a; cpu_set_t s; CPU_ZERO(&s); CPU_SET(cpu,&s); pthread_setaffinity_np(pthread_self(),sizeof s,&s);
 struct sched_param p={.sched_priority=prio}; if(pthread_setschedparam(pthread_self(),SCHED_FIFO,&p)) perror("fifo");
 static long long h[2][20001]; long long next=now()+1000000, mx=0, n=0, o100=0,o500=0,o1000=0;
 for(long long end=next+secs*1000000000LL; next<end; next+=1000000){ struct timespec ts={next/1000000000LL,next%1000000000LL};
  clock_nanosleep(CLOCK_MONOTONIC,TIMER_ABSTIME,&ts,0); long long l=(now()-next)/1000; if(l>20000)l=20000; h[cpu][l]++; n++; if(l>mx)mx=l; if(l>100)o100++; if(l>500)o500++; if(l>1000)o1000++; if(l>400&&mfd>=0){char b[96];int k=snprintf(b,96,"late cpu%ld lat %lld us\n",cpu,l);write(mfd,b,k);}}
 long long c=0,p50=0,p99=0,p999=0; for(int i=0;i<=20000;i++){c+=h[cpu][i]; if(!p50&&c>=n*0.5)p50=i; if(!p99&&c>=n*0.99)p99=i; if(!p999&&c>=n*0.999)p999=i;}
 printf("cpu%ld: n %lld p50 %lld p99 %lld p99.9 %lld max %lld us; >100us %lld >500us %lld >1ms %lld\n",cpu,n,p50,p99,p999,mx,o100,o500,o1000); return 0;}
int main(int c,char**v){ if(c>1)secs=atoi(v[1]); if(c>2)prio=atoi(v[2]); mlockall(MCL_CURRENT|MCL_FUTURE); mfd=open("/sys/kernel/tracing/instances/stork_rt/trace_marker",O_WRONLY); pthread_t t[2]; for(long i=0;i<2;i++)pthread_create(&t[i],0,run,(void*)i); for(int i=0;i<2;i++)pthread_join(t[i],0);}
