# The paper's Figs. 14–16 analogue: x, y and z of the commanded tool set points against time,
# with the actual tool (FK of the servoed joints) and the train. Data: timeseries.csv
# (`trackgrasp sim`, `trackgrasp arm`), columns read by name.
#   gnuplot -e "datafile='timeseries.csv'; outfile='setpoints_xyz.png'" setpoints_xyz.gp
set terminal pngcairo size 1000,900 font ",10"
set output outfile
set datafile separator ","
set datafile columnheaders
set multiplot layout 3,1 title "Commanded set points (x, y, z) against time"
set grid
set key outside right
set xlabel "time (s)"
set ylabel "x (m)"
plot datafile using "t_s":"train_x_m" with lines lw 1 lc rgb "#999999" title "train", \
     datafile using "t_s":"cmd_x_m" with lines lw 2 lc rgb "#d62728" title "commanded", \
     datafile using "t_s":"tool_x_m" with lines lw 1 lc rgb "#1f77b4" title "actual"
set ylabel "y (m)"
plot datafile using "t_s":"train_y_m" with lines lw 1 lc rgb "#999999" title "train", \
     datafile using "t_s":"cmd_y_m" with lines lw 2 lc rgb "#d62728" title "commanded", \
     datafile using "t_s":"tool_y_m" with lines lw 1 lc rgb "#1f77b4" title "actual"
set ylabel "z (m)"
plot datafile using "t_s":"train_z_m" with lines lw 1 lc rgb "#999999" title "train (rail top)", \
     datafile using "t_s":"cmd_z_m" with lines lw 2 lc rgb "#d62728" title "commanded", \
     datafile using "t_s":"tool_z_m" with lines lw 1 lc rgb "#1f77b4" title "actual"
unset multiplot
