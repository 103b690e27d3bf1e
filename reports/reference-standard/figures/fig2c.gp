# Fig. 2c: friction enhancement g = mu/mu_d(I) against sqrt(K) at fixed I and C, law g
# re-render: cd figures && gnuplot fig2c.gp
set terminal pngcairo size 800,560 font ',11'
set output 'fig2c.png'
set title "Fig. 2c:\nfriction enhancement g = mu/mu_d(I) against sqrt(K) at fixed I and C,\nlaw g" noenhanced
set xlabel 'sqrt(K)' noenhanced
set ylabel 'g = mu / mu_d(I)' noenhanced
set key outside right noenhanced
set grid
set datafile commentschars '#'
set offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05  # no point on the frame
plot 'fig2c.dat' index 0 using 1:2:3 with yerrorbars pt 7 lc 1 title 'C = 2, I = 0.052', \
     'fig2c.law.dat' index 0 using 1:2 with lines lc 1 lw 2 notitle, \
     'fig2c.law.dat' index 1 using 1:2 with lines lc 1 dt 2 notitle, \
     'fig2c.dat' index 1 using 1:2:3 with yerrorbars pt 7 lc 2 title 'C = 2, I = 0.17', \
     'fig2c.law.dat' index 2 using 1:2 with lines lc 2 lw 2 notitle, \
     'fig2c.law.dat' index 3 using 1:2 with lines lc 2 dt 2 notitle, \
     'fig2c.dat' index 2 using 1:2:3 with yerrorbars pt 7 lc 3 title 'C = 10, I = 0.052', \
     'fig2c.law.dat' index 4 using 1:2 with lines lc 3 lw 2 notitle, \
     'fig2c.law.dat' index 5 using 1:2 with lines lc 3 dt 2 notitle, \
     'fig2c.dat' index 3 using 1:2:3 with yerrorbars pt 7 lc 4 title 'C = 10, I = 0.17', \
     'fig2c.law.dat' index 6 using 1:2 with lines lc 4 lw 2 notitle, \
     'fig2c.law.dat' index 7 using 1:2 with lines lc 4 dt 2 notitle, \
     keyentry with lines lc 'black' lw 2 title 'fit: g', \
     keyentry with lines lc 'black' dt 2 title 'paper: g'
