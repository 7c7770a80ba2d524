# The paper's Fig. 17 analogue: the XY trajectory of the commanded set points over the true
# track (the train's path), with the actual tool and the measurements; the train's and the
# tool's places at t = 0 and the tool at the jaws' closure are marked. Data: timeseries.csv and
# run_marks.gp beside it (written by the same run).
#   gnuplot -e "datafile='timeseries.csv'; outfile='track_xy.png'" track_xy.gp
set terminal pngcairo size 900,800 font ",10"
set output outfile
set datafile separator ","
set datafile columnheaders
if (!exists("marks")) marks = "run_marks.gp"
load marks
set title "XY: set points over the train's path"
set xlabel "x (m)"
set ylabel "y (m)"
set size ratio -1
set grid
set key outside right
# Each mark is one point (a one-row inline data set, under the header line that
# `columnheaders` skips), so that it has its own key entry.
$start << EOD
mark,row
0,0
EOD
plot datafile using "train_x_m":"train_y_m" with lines lw 3 lc rgb "#bbbbbb" title "train path", \
     datafile using "meas_x_m":"meas_y_m" with points pt 7 ps 0.2 lc rgb "#2ca02c" title "measured", \
     datafile using "cmd_x_m":"cmd_y_m" with lines lw 1.5 lc rgb "#d62728" title "commanded", \
     datafile using "tool_x_m":"tool_y_m" with lines lw 1 lc rgb "#1f77b4" title "actual tool", \
     $start using (start_x):(start_y) with points pt 9 ps 2.2 lc rgb "black" title "train at t = 0", \
     $start using (tool0_x):(tool0_y) with points pt 6 ps 2.2 lw 2 lc rgb "#1f77b4" title "tool at t = 0", \
     $start using (grasp_x):(grasp_y) with points pt 3 ps 2.8 lw 2 lc rgb "#9467bd" \
         title (grasp_x == grasp_x ? "tool at closure" : "no closure")
