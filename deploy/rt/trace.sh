#!/bin/bash
# deploy/rt/trace.sh start | stop OUT: an ftrace instance "stork_rt" (root) with the scheduler,
# interrupt, softirq, page-fault and workqueue events used in docs/realtime.md "Interference";
# stop writes the text trace to OUT and removes the instance.
I=/sys/kernel/tracing/instances/stork_rt
case $1 in
start)
  mkdir -p $I
  echo 0 > $I/tracing_on
  echo 60000 > $I/buffer_size_kb
  echo > $I/trace
  for e in sched/sched_switch sched/sched_wakeup sched/sched_waking sched/sched_migrate_task irq/irq_handler_entry irq/irq_handler_exit irq/softirq_entry irq/softirq_exit exceptions/page_fault_user exceptions/page_fault_kernel irq_vectors/local_timer_entry irq_vectors/reschedule_entry irq_vectors/call_function_entry irq_vectors/call_function_single_entry workqueue/workqueue_execute_start workqueue/workqueue_execute_end; do
    echo 1 > $I/events/$e/enable || echo "no $e"
  done
  echo 1 > $I/tracing_on ;;
stop)
  echo 0 > $I/tracing_on
  cat $I/trace > $2
  echo 0 > $I/events/enable
  echo > $I/trace
  rmdir $I ;;
esac
