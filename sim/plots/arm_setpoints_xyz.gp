# The paper's Figs. 15–17 analogue: x, y and z of the commanded tool set points against time,
# with the actual tool (FK of the servoed joints) and the train. Data: arm_timeseries.csv.
#   gnuplot -e "datafile='arm_timeseries.csv'; outfile='arm_setpoints_xyz.png'" arm_setpoints_xyz.gp
set terminal pngcairo size 1000,900 font ",10"
set output outfile
set datafile separator ","
set multiplot layout 3,1 title "Commanded set points (x, y, z) against time"
set grid
set key outside right
set xlabel "time (s)"
set ylabel "x (m)"
plot datafile every ::1 using 1:3 with lines lw 1 lc rgb "#999999" title "train", \
     datafile every ::1 using 1:13 with lines lw 2 lc rgb "#d62728" title "commanded", \
     datafile every ::1 using 1:16 with lines lw 1 lc rgb "#1f77b4" title "actual"
set ylabel "y (m)"
plot datafile every ::1 using 1:4 with lines lw 1 lc rgb "#999999" title "train", \
     datafile every ::1 using 1:14 with lines lw 2 lc rgb "#d62728" title "commanded", \
     datafile every ::1 using 1:17 with lines lw 1 lc rgb "#1f77b4" title "actual"
set ylabel "z (m)"
plot datafile every ::1 using 1:5 with lines lw 1 lc rgb "#999999" title "train (rail top)", \
     datafile every ::1 using 1:15 with lines lw 2 lc rgb "#d62728" title "commanded", \
     datafile every ::1 using 1:18 with lines lw 1 lc rgb "#1f77b4" title "actual"
unset multiplot
