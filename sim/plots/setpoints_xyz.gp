# The paper's Figs. 14–16 analogue: x, y and z of the commanded tool set points against time,
# with the actual tool (FK of the servoed joints) and the train; a fourth panel gives the errors
# against time on a log scale: the tool's cross- and along-track displacement from the true
# grasp point (mm, |value|, until the schema is DONE) and the host's packet against the true train at the instant it
# predicts (mm, 3-D). The schema's states are shaded and the jaw closure is marked in every
# panel. Data: timeseries.csv (`trackgrasp sim`, `trackgrasp arm`), columns read by name, and
# run_marks.gp beside it (the states and events, written by the same run).
#   gnuplot -e "datafile='timeseries.csv'; outfile='setpoints_xyz.png'" setpoints_xyz.gp
set terminal pngcairo size 1000,1150 font ",10"
set output outfile
set datafile separator ","
set datafile columnheaders
if (!exists("marks")) marks = "run_marks.gp"
load marks
state_colour(s) = s eq "ACQUIRE" ? "#d9d9d9" : s eq "TRACK" ? "#9ecae1" : \
                  s eq "INTERCEPT" ? "#fdd0a2" : s eq "GRASP" ? "#fc9272" : \
                  s eq "LIFT" ? "#a1d99b" : s eq "ABORT" ? "#bcbddc" : "#f0f0f0"
n_states = exists("state_t0") ? |state_t0| : 0
do for [i=1:n_states] {
  set object i rect from first state_t0[i], graph 0 to first state_t1[i], graph 1 \
      fc rgb state_colour(state_name[i]) fs solid 0.45 noborder behind
}
if (closure_t == closure_t) {  # not NaN: the jaws closed
  set arrow 1 from first closure_t, graph 0 to first closure_t, graph 1 nohead dt 2 lw 1.5 lc rgb "black"
  set label 1 "closure" at first closure_t, graph 0.95 offset 0.5,0 font ",9"
}
# One key entry per state that occurs (the first stretch of each).
first_of(i) = i == 1 ? 1 : (sum [k=1:i-1] (state_name[k] eq state_name[i] ? 1 : 0)) == 0
set multiplot layout 4,1 title "Commanded set points (x, y, z) and errors against time (states shaded)"
set grid front
set lmargin at screen 0.08
set rmargin at screen 0.80
set key outside right
set xlabel "time (s)"
set ylabel "x (m)"
plot datafile using "t_s":"train_x_m" with lines lw 1 lc rgb "#666666" title "train", \
     datafile using "t_s":"cmd_x_m" with lines lw 2 lc rgb "#d62728" title "commanded", \
     datafile using "t_s":"tool_x_m" with lines lw 1 lc rgb "#1f77b4" title "actual", \
     for [i=1:n_states] (first_of(i) ? NaN : 1/0) with boxes fs solid 0.45 noborder \
         lc rgb state_colour(state_name[i]) title (first_of(i) ? state_name[i] : "")
set ylabel "y (m)"
plot datafile using "t_s":"train_y_m" with lines lw 1 lc rgb "#666666" title "train", \
     datafile using "t_s":"cmd_y_m" with lines lw 2 lc rgb "#d62728" title "commanded", \
     datafile using "t_s":"tool_y_m" with lines lw 1 lc rgb "#1f77b4" title "actual"
set ylabel "z (m)"
plot datafile using "t_s":"train_z_m" with lines lw 1 lc rgb "#666666" title "train (rail top)", \
     datafile using "t_s":"cmd_z_m" with lines lw 2 lc rgb "#d62728" title "commanded", \
     datafile using "t_s":"tool_z_m" with lines lw 1 lc rgb "#1f77b4" title "actual"
set ylabel "error (mm, log)"
set logscale y
set yrange [0.1:*]
held(v) = strcol("state") eq "DONE" ? NaN : abs(v)  # after the lift the train is held
plot datafile using "t_s":(held(column("cross_mm"))) with lines lw 1 lc rgb "#d62728" title "tool cross-track", \
     datafile using "t_s":(held(column("along_mm"))) with lines lw 1 lc rgb "#1f77b4" title "tool along-track", \
     datafile using "t_s":"host_pred_error_mm" with lines lw 1 lc rgb "#2ca02c" title "host prediction"
unset multiplot
