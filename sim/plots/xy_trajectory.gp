# XY trajectory over one lap: truth, measurements, and each filter's prediction (made H
# seconds earlier) of where the train is. Columns: t, true x, true y, meas x, meas y, then
# one x,y pair per filter in the order of `filters` (a space-separated list).
set terminal pngcairo size 900,800 font ",10"
set output outfile
set title sprintf("XY: truth vs %s s predictions (one lap)", horizon)
set xlabel "x (m)"
set ylabel "y (m)"
set size ratio -1
set key outside right
set grid
n = words(filters)
plot datafile using 4:5 with points pt 7 ps 0.25 lc rgb "#bbbbbb" title "measured", \
     datafile using 2:3 with lines lw 2 lc rgb "black" title "truth", \
     for [i=1:n] datafile using (column(4+2*i)):(column(5+2*i)) with lines lw 1 title word(filters, i)
