# The paper's Fig. 17 analogue: the XY trajectory of the commanded set points over the true
# track (the train's path), with the actual tool and the measurements. Data: timeseries.csv.
#   gnuplot -e "datafile='timeseries.csv'; outfile='track_xy.png'" track_xy.gp
set terminal pngcairo size 900,800 font ",10"
set output outfile
set datafile separator ","
set datafile columnheaders
set title "XY: set points over the train's path"
set xlabel "x (m)"
set ylabel "y (m)"
set size ratio -1
set grid
set key outside right
plot datafile using "train_x_m":"train_y_m" with lines lw 3 lc rgb "#bbbbbb" title "train path", \
     datafile using "meas_x_m":"meas_y_m" with points pt 7 ps 0.2 lc rgb "#2ca02c" title "measured", \
     datafile using "cmd_x_m":"cmd_y_m" with lines lw 1.5 lc rgb "#d62728" title "commanded", \
     datafile using "tool_x_m":"tool_y_m" with lines lw 1 lc rgb "#1f77b4" title "actual tool"
