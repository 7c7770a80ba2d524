# The paper's Fig. 18 analogue: the XY trajectory of the commanded set points over the true
# track (the train's path), with the actual tool. Data: arm_timeseries.csv.
set terminal pngcairo size 900,800 font ",10"
set output outfile
set datafile separator ","
set title "XY: set points over the train's path"
set xlabel "x (m)"
set ylabel "y (m)"
set size ratio -1
set grid
set key outside right
plot datafile every ::1 using 3:4 with lines lw 3 lc rgb "#bbbbbb" title "train path", \
     datafile every ::1 using 13:14 with lines lw 1.5 lc rgb "#d62728" title "commanded", \
     datafile every ::1 using 16:17 with lines lw 1 lc rgb "#1f77b4" title "actual tool"
